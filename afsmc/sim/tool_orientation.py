"""The tool's measured and desired orientation along a run of a pose or pointing task, as
quaternions (w, x, y, z), world frame: what the log's /task and the viewer's tool and target
frames show (``afsmc.sim.result.ORIENTATION_SERIES``).

Both loops record the true tool's rotation at every control step (the readable loop from the
plant's tool frame, the compiled one from MuJoCo's ``xmat`` of the tool); the desired one is
the path's R_d at the recorded times.
"""

from __future__ import annotations

import numpy as np

__all__ = ["quats_of"]


def quats_of(R: np.ndarray) -> np.ndarray:
    """Quaternions (N, 4) (w, x, y, z; w >= 0) of rotation matrices R (N, 3, 3) or (N, 9)
    (row-major): each from its largest of 1 + trace, 1 + 2 R_ii - trace (Shepperd), as
    ``mju_mat2Quat`` does, at once for all N."""
    R = np.asarray(R, dtype=float).reshape(-1, 3, 3)
    tr = np.trace(R, axis1=1, axis2=2)
    d = np.stack([tr, R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]], axis=1)
    d[:, 1:] = 2.0 * d[:, 1:] - tr[:, None]
    pick = np.argmax(d, axis=1)
    s = np.sqrt(np.maximum(1.0 + d[np.arange(len(R)), pick], 1e-300))
    q = np.zeros((len(R), 4))
    a, b, c = R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]
    xy, xz, yz = R[:, 0, 1] + R[:, 1, 0], R[:, 0, 2] + R[:, 2, 0], R[:, 1, 2] + R[:, 2, 1]
    for k, row in enumerate((np.stack([s * s, a, b, c], 1), np.stack([a, s * s, xy, xz], 1),
                             np.stack([b, xy, s * s, yz], 1), np.stack([c, xz, yz, s * s], 1))):
        q[pick == k] = row[pick == k]
    q /= (2.0 * s)[:, None]
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q[q[:, 0] < 0.0] *= -1.0
    return q
