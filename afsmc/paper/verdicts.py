"""The report's sentences that state a result, each decided by a comparison made here.

Every function takes plain numbers (computed from the runs, the scenarios or the paper's table in
``afsmc.paper.results``) and returns Markdown; none holds a number of its own except the thresholds
named below, which the sentences quote.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from afsmc.paper.claims import CHATTER_RATIO

__all__ = [
    "CHATTER_FACTOR",
    "FACTOR_SAME_ORDER",
    "JUMP_TOLERANCE",
    "MODEL_DOMINATED",
    "MOST_OF_THE_TIME",
    "SAME_TORQUE",
    "baseline_lines",
    "claim_line",
    "cost_paragraph",
    "error_ratio_summary",
    "fsmc_torque_paragraph",
    "num",
    "payload_paragraph",
    "shahnazi_paragraph",
    "smc_torque_paragraph",
    "torque_claim_line",
]

#: "does not chatter": a chattering index at least this many times below SMC's (the studies'
#: threshold, one home: afsmc.paper.claims)
CHATTER_FACTOR = CHATTER_RATIO
#: two torques are "of the same order" when their ratio lies within [1/F, F]
FACTOR_SAME_ORDER = 2.0
#: the torque "is mostly model compensation" when the robust part's rms share is below this
MODEL_DOMINATED = 0.1
#: "smaller in most of the time": smaller at more than this share of the samples, per joint
MOST_OF_THE_TIME = 0.5
#: two torques "cannot be told apart" when they differ by less than this share of the peak
SAME_TORQUE = 0.01


def num(value: float) -> str:
    """A number in prose: three significant digits; scientific below 1e-3 (as in the tables),
    whole numbers from 1000 up."""
    if value is None or not math.isfinite(value):
        return "-"
    if value == 0 or 1e-3 <= abs(value) < 1e3:
        return f"{value:.3g}"
    return f"{value:.0f}" if abs(value) >= 1e3 else f"{value:.2e}"


def _finite(*values: float) -> bool:
    return all(v is not None and math.isfinite(v) for v in values)


def _verdict(holds: bool | None) -> str:
    if holds is None:
        return "**undecided** (a run failed or has no samples after convergence)"
    return "**holds**" if holds else "**does not hold**"


def claim_line(text: str, kind: str, better, worse) -> str:
    """One claim of the paper that run A beats run B, checked on our numbers.

    ``kind`` "accuracy": ``better``/``worse`` are the max tracking errors (m) and the claim
    holds when A's is smaller; "chattering": they are the chattering indices (C_1, C_2) per
    joint (N m/step), and the claim holds when A's is at least CHATTER_FACTOR times below B's
    (SMC's) on each joint.
    """
    if kind == "accuracy":
        if not _finite(better, worse):
            return f"- {text}: {_verdict(None)}"
        holds = better < worse
        detail = f"max error {num(better)} m against {num(worse)} m"
    else:
        if not _finite(*better, *worse):
            return f"- {text}: {_verdict(None)}"
        holds = all(b * CHATTER_FACTOR < w for b, w in zip(better, worse, strict=True))
        detail = (f"C_1 / C_2 = {num(better[0])} / {num(better[1])} against SMC's "
                  f"{num(worse[0])} / {num(worse[1])} N m/step; holds when at least "
                  f"{CHATTER_FACTOR:g}x lower on each joint")
    return f"- {text}: {_verdict(holds)} ({detail})"


def error_ratio_summary(cells: Sequence[tuple[str, float]]) -> str:
    """One sentence over the table's ratio cells (ours / paper), labelled e.g. "SMC (36) e_y"."""
    known = [(label, r) for label, r in cells if _finite(r)]
    if not known:
        return "No error ratio could be computed (every run failed)."
    larger = [(label, r) for label, r in known if r > 1]
    smaller = [(label, r) for label, r in known if r <= 1]
    parts = [f"Of the {len(cells)} error cells, ours are larger than the paper's in "
             f"{len(larger)}"]
    if larger:
        lo, hi = min(r for _, r in larger), max(r for _, r in larger)
        parts.append(f" ({num(lo)} to {num(hi)} times)" if len(larger) > 1
                     else f" ({num(lo)} times)")
    parts.append(f" and smaller or equal in {len(smaller)}")
    if smaller:
        parts.append(" (" + ", ".join(f"{label}: {num(r)}" for label, r in smaller) + ")")
    missing = len(cells) - len(known)
    if missing:
        parts.append(f"; {missing} not computed (failed runs)")
    return "".join(parts) + "."


def smc_torque_paragraph(*, paper_band, our_band, swing, K, K_source: str,
                         chattering_smc, chattering_fsmc) -> str:
    """SMC's chattering band against the paper's and against what K sgn(s) can swing.

    paper_band, our_band: ((lo, hi) joint 1, (lo, hi) joint 2) in N m; swing (2,) N m: the
    largest peak-to-peak of J_hat^T K sgn(s) on our path; K (2,) N; K_source: e.g. "Table 2's";
    chattering_smc, chattering_fsmc: (C_1, C_2) in N m per step.
    """
    paper_width = [hi - lo for lo, hi in paper_band]
    ours = " and ".join(f"{num(lo)}..{num(hi)} N m (joint {j + 1})"
                        for j, (lo, hi) in enumerate(our_band))
    wider = [j for j in range(2) if paper_width[j] > swing[j]]
    if wider:
        joints = " and ".join(f"joint {j + 1}" for j in wider)
        verdict = (f"the paper's band is wider than that on {joints}, so it implies a larger K "
                   "(or another unit) than the one used here")
    else:
        verdict = "the paper's band fits within that bound on both joints"
    band = " and ".join(f"{num(lo)}..{num(hi)} N m (joint {j + 1})"
                        for j, (lo, hi) in enumerate(paper_band))
    return (f"**SMC torques.** The paper reports a chattering band of {band}, "
            f"{num(paper_width[0])} and {num(paper_width[1])} N m from low to high; ours after "
            "convergence "
            f"spans {ours}. With {K_source} K = ({num(K[0])}, {num(K[1])}) N the switching term "
            f"J_hat^T K sgn(s) can swing the torques by at most {num(swing[0])} / "
            f"{num(swing[1])} N m peak to peak on this path (2 sum_i |J_hat,ij| K_i): {verdict}. "
            f"The chattering index C_1 / C_2 is {num(chattering_smc[0])} / "
            f"{num(chattering_smc[1])} N m per step for SMC against {num(chattering_fsmc[0])} / "
            f"{num(chattering_fsmc[1])} for FSMC.")


def fsmc_torque_paragraph(*, paper_max, ours_max, robust_share) -> str:
    """FSMC's peak torques after convergence against the paper's, and what they are made of.

    paper_max, ours_max (2,) N m; robust_share (2,): rms share of tau - J_hat^T F_hat.
    """
    ratio = [o / p for o, p in zip(ours_max, paper_max, strict=True)]
    same = [1 / FACTOR_SAME_ORDER <= r <= FACTOR_SAME_ORDER for r in ratio]
    if all(same):
        size = f"within a factor of {FACTOR_SAME_ORDER:g} of the paper's on both joints"
    elif any(same):
        j = same.index(True) + 1
        size = (f"within a factor of {FACTOR_SAME_ORDER:g} of the paper's on joint {j} only")
    else:
        size = f"not within a factor of {FACTOR_SAME_ORDER:g} of the paper's on either joint"
    text = (f"**FSMC torques.** Ours peak at {num(ours_max[0])} and {num(ours_max[1])} N m after "
            f"convergence, beside the paper's {num(paper_max[0])} and {num(paper_max[1])} N m "
            f"(ratios {num(ratio[0])} and {num(ratio[1])}): {size}.")
    if _finite(*robust_share):
        share = (f" The part of our torque that is not the model compensation J_hat^T F_hat "
                 f"(eq. 20) has an rms of {100 * robust_share[0]:.2g} % and "
                 f"{100 * robust_share[1]:.2g} % of the torque's")
        if max(robust_share) < MODEL_DOMINATED:
            share += (", so on this smooth law the torque is set by the arm and the path "
                      "through F_hat, not by the fuzzy term.")
        else:
            share += "."
        text += share
    return text


def torque_claim_line(text: str, share, effort_ratio: float, difference, peak) -> str:
    """The paper's "A's torques are smaller than B's (most of the time)", checked on our runs.

    share (2,): the share of samples after convergence at which |tau_A| < |tau_B|, per joint;
    effort_ratio: A's control effort over B's (integral of tau^2 over the whole run);
    difference (2,): max |tau_A - tau_B| after convergence (N m); peak (2,): B's max |tau|
    after convergence (N m), to say how large that difference is.
    """
    if not _finite(*share, effort_ratio, *difference, *peak):
        return f"- {text}: {_verdict(None)}"
    relative = [d / p for d, p in zip(difference, peak, strict=True)]
    if max(relative) < SAME_TORQUE:
        verdict = "**cannot be told apart**"
    else:
        verdict = _verdict(min(share) > MOST_OF_THE_TIME)
    return (f"- {text}: {verdict} (criterion: smaller at more than {100 * MOST_OF_THE_TIME:g} % "
            f"of the samples after convergence on both joints, unless the torques agree to "
            f"within {100 * SAME_TORQUE:g} % of the peak. Measured: smaller at "
            f"{100 * share[0]:.3g} % / {100 * share[1]:.3g} % of the samples, joint 1 / 2; "
            f"largest difference {num(difference[0])} / {num(difference[1])} N m, "
            f"{100 * relative[0]:.2g} % / {100 * relative[1]:.2g} % of the peak; control effort "
            f"ratio {num(effort_ratio)})")


def shahnazi_paragraph(*, err_shahnazi: float, err_80: float, params_shahnazi: int,
                       params_80: int) -> str:
    """Our reconstruction of [38] against AFSMC (80): max errors (m), adapted parameters."""
    if not _finite(err_shahnazi, err_80):
        return f"**Shahnazi [38].** The comparison is {_verdict(None)}."
    better = err_shahnazi < err_80
    how = ("tracks better than AFSMC (80), the opposite of the paper's Fig. 15 vs 12"
           if better else "tracks worse than AFSMC (80), as the paper's Fig. 15 vs 12 reports")
    return (f"**Shahnazi [38].** Our reconstruction {how} (max error {num(err_shahnazi)} m "
            f"against {num(err_80)} m, ratio {num(err_shahnazi / err_80)}), adapting "
            f"{params_shahnazi} parameters against {params_80}. Its equations are our "
            "reconstruction (docs/paper.md), so this says nothing about [38] itself.")


def baseline_lines(reference: str, reference_err: float,
                   others: Sequence[tuple[str, str, float]]) -> list[str]:
    """Each baseline (run, law, max error in m) against the reference law's max error."""
    out = []
    for run, law, err in others:
        name = run if run == law else f"{run} ({law})"
        if not _finite(err, reference_err):
            out.append(f"- {name}: {_verdict(None)}")
            continue
        ratio = err / reference_err
        word = "more precisely than" if ratio < 1 else "less precisely than"
        out.append(f"- {name} tracks {word} {reference}: max error {num(err)} m, "
                   f"{num(ratio)} times {reference}'s {num(reference_err)} m.")
    return out


def _cheaper(a: float, b: float, noise: float) -> bool | None:
    """a < b, or None when the two differ by less than the timing noise (relative)."""
    if abs(a - b) <= noise * min(a, b):
        return None
    return a < b


def cost_paragraph(*, cost: dict[str, float], spread: dict[str, float], params: dict[str, int],
                   rules: dict[str, int], smc: str, afsmc61: str, afsmc80: str,
                   shahnazi: str) -> str:
    """The cost of the laws (us per call) as measured, and the paper's cost claim checked:
    (80) is cheaper than (61) and than [38]. ``spread``: each run's relative timing noise;
    a difference below the larger noise of the two decides nothing. Keys are run names."""
    c80, c61, csh, csmc = cost[afsmc80], cost[afsmc61], cost[shahnazi], cost[smc]
    noise = max(spread.get(n, 0.0) for n in (afsmc80, afsmc61, shahnazi))
    against = [_cheaper(c80, c61, noise), _cheaper(c80, csh, noise)]
    if False in against:
        verdict = _verdict(False)
    elif None in against:
        verdict = ("**undecided** (a difference lies within the timing spread of "
                   f"{100 * noise:.2g} %)")
    else:
        verdict = _verdict(True)
    return (f"SMC (36), whose law adds only K sgn(s) + beta s to the nominal model (J, M_x, "
            f"H_x) that every law evaluates, costs {num(csmc)} us per call against AFSMC (80)'s "
            f"{num(c80)} us. The paper's claim that (80) with {rules[afsmc80]} rules is cheaper "
            f"than (61) with {rules[afsmc61]} rules ({num(c61)} us) and than [38] "
            f"({num(csh)} us, {params[shahnazi]} adapted parameters against "
            f"{params[afsmc80]}): {verdict}. Python timings: the fastest of interleaved rounds "
            f"(spread between rounds up to {100 * max(spread.values(), default=0.0):.2g} %); "
            "compare the rows of this table with each other only.")


#: a jump of the error "is the offset" when it lies within this fraction of |offset|
JUMP_TOLERANCE = 0.1


def payload_paragraph(events: Sequence[tuple[str, float, float, float, float]]) -> str:
    """Over every payload event (run, t s, |offset| m, jump of |e| m, recovery s): does the error
    jump by the offset (the measured point moving with the payload), and how fast it recovers."""
    if not events:
        return "No payload event falls within these runs."
    off = [(run, t, move, jump) for run, t, move, jump, _ in events
           if not (_finite(move, jump) and abs(jump - move) <= JUMP_TOLERANCE * move)]
    if not off:
        every = "the one event" if len(events) == 1 else (
            "both events" if len(events) == 2 else f"all {len(events)} events")
        text = (f"At {every} the error jumps by the payload's offset to within "
                f"{100 * JUMP_TOLERANCE:g} %: the tip sensor's point moves with the payload at "
                "once.")
    else:
        text = (f"At {len(events) - len(off)} of {len(events)} events the error jumps by the "
                f"payload's offset to within {100 * JUMP_TOLERANCE:g} %; not at "
                + ", ".join(f"{run} t = {t:g} s (jump {num(j)} m, offset {num(m)} m)"
                            for run, t, m, j in off) + ".")
    rec = [r for *_, r in events]
    if all(_finite(r) for r in rec):
        text += (f" The controller brings the error below 10 % of its peak within "
                 f"{num(max(rec))} s of every event.")
    else:
        stuck = [f"{run} t = {t:g} s" for run, t, _, _, r in events if not _finite(r)]
        text += " It never falls below 10 % of its peak after " + ", ".join(stuck) + "."
    return text
