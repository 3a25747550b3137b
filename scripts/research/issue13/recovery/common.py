import numpy as np
A_, B_, P_, N_ = 0.01, 0.02, 43.2, 5

def load(tag, t):
    """The dump of diag_dump.rs.txt: particles (x, y, kind), points and particle stresses at time t."""
    par = np.genfromtxt(f"/tmp/diag_{tag}_particles.csv", delimiter=",", names=True)
    pts = np.genfromtxt(f"/tmp/diag_{tag}_points_{t}.csv", delimiter=",", names=True)
    ps = np.genfromtxt(f"/tmp/diag_{tag}_pstress_{t}.csv", delimiter=",", names=True)
    return par, pts, ps

def hoop(x, y, s):
    r = np.hypot(x, y); c, sn = x / r, y / r
    return s[..., 0] * sn * sn + s[..., 1] * c * c - 2 * s[..., 2] * sn * c

def radial(x, y, s):
    r = np.hypot(x, y); c, sn = x / r, y / r
    return s[..., 0] * c * c + s[..., 1] * sn * sn + 2 * s[..., 2] * sn * c

def bailey_t(r, n=N_, a=A_, b=B_, p=P_):
    D = (b / a) ** (2 / n) - 1
    return p * (1 - (1 - 2 / n) * (b / r) ** (2 / n)) / D
