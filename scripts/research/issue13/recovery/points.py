"""Scatter of the strain points' hoop stress about Bailey's sigma_theta(r) by distance from the
bore (bands of half a spacing), and the three points of every bore particle's own cell, for a
dumped state (README.md). Run: python3 points.py 22387.21"""
import sys, os
sys.path.insert(0, os.path.dirname(__file__))
from rec import *

t = sys.argv[1] if len(sys.argv) > 1 else "22387.21"
h = 0.0005
D = setup("tube", t, h)
Q, S, X = D["Q"], D["S"], D["X"]
r = np.hypot(*Q.T)
e = hoop(Q[:, 0], Q[:, 1], S) / bailey_t(r) - 1
for k in range(8):
    m = (r - A_ >= k * h / 2) & (r - A_ < (k + 1) * h / 2)
    if m.any():
        print(f"{k * 0.5:.1f}-{(k + 1) * 0.5:.1f} l0 from the bore: {m.sum():4d} points, hoop error mean {100 * e[m].mean():+.2f} %, sd {100 * e[m].std():.2f} %, max {100 * np.abs(e[m]).max():.2f} %")
print("bore particles: angle, hoop error of the 3 points of the own cell (%)")
for i in sorted(bore(D, A_), key=lambda i: np.arctan2(X[i][1], X[i][0])):
    print(f"{np.degrees(np.arctan2(X[i][1], X[i][0])):5.1f}  " + " ".join(f"{100 * e[q]:+5.1f}" for q in D["first"][i]))
