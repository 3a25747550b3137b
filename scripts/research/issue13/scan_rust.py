"""Resolution / particle-arrangement / radius scan of the most unstable eigenvalue of the
current (Rust) lsmps creep-rate operator M (Norton n=1), quarter tube."""
import sys, numpy as np
from common import *
from spectrum import analyse
for mode in ['lattice', 'rings']:
    for nw in [5, 10, 20]:
        m, f, p = tube_model(nw, 'rust', mode=mode)
        analyse(m, f'rust tube {mode} nwall={nw}')
for rad in [2.5, 3.5]:
    m, f, p = tube_model(10, 'rust', radius=rad)
    analyse(m, f'rust tube lattice nwall=10 radius={rad}')
