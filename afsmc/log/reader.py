"""MCAP log -> arrays: the inverse of the writer, for compare, validate and tests.

Reads with the ``mcap`` library; every channel decodes through the protobuf descriptors stored
in the file (mcap-protobuf-support). Any unreadable or incomplete log is a
``UserError`` that names the file.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import orjson
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from afsmc.errors import UserError
from afsmc.log import contract as S
from afsmc.sim.result import ORIENTATION_SERIES, SERIES, EventRecord, RunResult

__all__ = ["LogData", "read", "read_summary"]

_LEVEL_NAMES = {2: "info", 3: "warning", 4: "error", 5: "error", 1: "info"}


@dataclass
class LogData:
    """A log read back: the run's arrays, the metadata records and the attachments."""

    result: RunResult
    metadata: dict[str, dict[str, str]]
    attachments: dict[str, bytes]
    topics: dict[str, str]  # topic -> schema name
    message_counts: dict[str, int]

    @property
    def scenario_yaml(self) -> str:
        return self.attachments.get(S.ATTACHMENT_SCENARIO, b"").decode()

    @property
    def model_xml(self) -> str | None:
        data = self.attachments.get(S.ATTACHMENT_MODEL)
        return None if data is None else data.decode()


def _open(path: Path):
    if not path.is_file():
        raise UserError(f"{path}: no such log file")
    return path.open("rb")


def read_summary(path: Path | str) -> tuple[dict[str, str], dict[str, dict[str, str]],
                                             dict[str, bytes]]:
    """(topics -> schema name, metadata, attachments), without reading the messages."""
    p = Path(path)
    try:
        with _open(p) as f:
            reader = make_reader(f, validate_crcs=True)
            summary = reader.get_summary()
            if summary is None:
                raise UserError(f"{p}: not a complete MCAP log (no summary: truncated?)")
            schemas = summary.schemas
            topics = {ch.topic: schemas[ch.schema_id].name if ch.schema_id in schemas else ""
                      for ch in summary.channels.values()}
            metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
            attachments = {a.name: a.data for a in reader.iter_attachments()}
    except UserError:
        raise
    except Exception as exc:  # the file is untrusted input: any decoding failure is bad input
        raise UserError(f"{p}: not a readable MCAP log ({type(exc).__name__}: {exc})") from None
    return topics, metadata, attachments


def read(path: Path | str) -> LogData:
    """Read a log written by ``afsmc.log.write`` back into a ``RunResult``.

    Raises ``UserError`` (one line) for a file that is missing, not MCAP, truncated, corrupt
    (bad chunk CRC or compression, undecodable records) or not an afsmc log.
    """
    p = Path(path)
    try:
        return _read(p)
    except UserError:
        raise
    except Exception as exc:  # the file is untrusted input: any decoding failure is bad input
        raise UserError(f"{p}: not a readable MCAP log ({type(exc).__name__}: {exc})") from None


def _read(p: Path) -> LogData:
    topics, metadata, attachments = read_summary(p)
    for name in (S.ATTACHMENT_SCENARIO, S.ATTACHMENT_MODEL):  # text, or the log is corrupt
        if name in attachments:
            attachments[name].decode()
    if S.METADATA_RUN not in metadata:
        missing = [t for t in S.DATA_TOPICS if t not in topics]
        what = f"topic {missing[0]}" if missing else f"metadata record {S.METADATA_RUN}"
        raise UserError(f"{p}: missing {what} (not an afsmc log?)")
    run = metadata[S.METADATA_RUN]
    # a run that failed before its first step has no data messages, hence no data channels
    missing = [t for t in S.DATA_TOPICS if t not in topics]
    if missing and run.get("steps") != "0":
        raise UserError(f"{p}: missing topic {missing[0]} (not an afsmc log?)")

    labels = tuple(orjson.loads(run.get("state_labels", "[]")))
    term_names = tuple(orjson.loads(run.get("term_names", "[]")))
    columns: dict[str, list] = {k: [] for k in (*SERIES, *ORIENTATION_SERIES)}
    terms: dict[str, list] = {k: [] for k in term_names}
    state: list[list[float]] = []
    times: list[float] = []
    events: list[EventRecord] = []
    counts = dict.fromkeys(topics, 0)
    task_keys = [f.name for f in S.task_fields()[1:]]
    joint_names: list[str] = []
    with _open(p) as f:
        reader = make_reader(f, validate_crcs=True, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages(topics=list(S.TOPICS)):
            topic = channel.topic
            counts[topic] += 1
            if topic == S.TASK:
                times.append(msg.t)
                for key in task_keys:
                    columns[key].append(list(getattr(msg, key)))
            elif topic == S.CONTROL:
                columns["F"].append(list(msg.F))
                columns["tau"].append(list(msg.tau))
                for name in term_names:
                    terms[name].append(list(getattr(msg, name)))
            elif topic == S.ADAPTATION:
                state.append([getattr(msg.state, label) for label in labels])
            elif topic == S.DISTURBANCE:
                columns["F_ext"].append(list(msg.F_ext))
                columns["tau_ext"].append(list(msg.tau_ext))
            elif topic == S.JOINT_STATES:
                if not joint_names:
                    joint_names = [j.name for j in msg.joints]
                columns["q"].append([j.position for j in msg.joints])
                columns["qd"].append([j.velocity for j in msg.joints])
            elif topic == S.EVENTS:
                text = msg.message
                kind = text[1:text.index("]")] if text.startswith("[") else "log"
                t = msg.timestamp.seconds + 1e-9 * msg.timestamp.nanos
                events.append(EventRecord(t, -1, kind, text[len(kind) + 3:],
                                          _LEVEL_NAMES.get(int(msg.level), "info")))
    if S.METADATA_EVENTS in metadata:  # the full records (with payload data), in run order
        events = [EventRecord(float(e["t"]), int(e["step"]), e["kind"], e["message"],
                              e["level"], dict(e["data"]))
                  for e in orjson.loads(metadata[S.METADATA_EVENTS]["events"])]
    n = len(times)

    lengths = {k: len(v) for k, v in columns.items()} | {"state": len(state)}
    if any(length != n for length in lengths.values()):
        raise UserError(f"{p}: topics disagree on the number of steps {lengths}")
    series = {k: _rows(v, n) for k, v in columns.items()}
    for key in ORIENTATION_SERIES:  # a task without orientation has none
        if series[key].shape[1] == 0:
            del series[key]
    result = RunResult(
        name=run.get("scenario", ""), controller=run.get("controller", ""),
        dt=float(run.get("dt", "nan")) * int(run.get("every", "1")),
        t=np.asarray(times, dtype=float), series=series,
        terms={k: _rows(v, n) for k, v in terms.items()},
        state=np.asarray(state, dtype=float).reshape(n, len(labels)), state_labels=labels,
        status=run.get("status", ""), message=run.get("message", ""), events=events,
        info={"seed": run.get("seed"), "backend": run.get("backend"),
              "every": int(run.get("every", "1")), "control_dt": float(run.get("dt", "nan")),
              "joints": tuple(joint_names), "arm_engine": run.get("arm_engine"),
              **({"task": run["task"]} if "task" in run else {}),
              **({"task_axes": tuple(orjson.loads(run["task_axes"]))} if "task_axes" in run
                 else {}),
              **({"grasp_frame": orjson.loads(run["grasp_frame"])} if "grasp_frame" in run
                 else {})})
    _arm_from_scenario(result, attachments.get(S.ATTACHMENT_SCENARIO, b""))
    return LogData(result, metadata, attachments, topics, counts)


def _rows(values: list, n: int) -> np.ndarray:
    """(n, width) from n rows (the paper's arm: 2 wide; any arm: m task axes, n joints)."""
    arr = np.asarray(values, dtype=float)
    if not n:
        return np.zeros((0, 2))
    return arr.reshape(n, -1) if arr.size else np.zeros((n, 0))


def _arm_from_scenario(result: RunResult, scenario_yaml: bytes) -> None:
    """The true arm and initial payload, for a log to be rewritten (e.g. by a test)."""
    import yaml

    from afsmc.scenario.yaml_io import load_yaml

    try:
        plant = (load_yaml(scenario_yaml) or {}).get("plant") or {}
        result.info["payload0"] = plant.get("payload")
        result.info["arm"] = {k: float(plant[k]) for k in ("L1", "L2", "m1", "m2", "g")}
    except (yaml.YAMLError, AttributeError, KeyError, TypeError, ValueError):
        pass

