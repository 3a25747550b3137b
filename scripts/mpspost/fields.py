"""Derived per-particle quantities of the fields of preload.h5 and creep.h5.

The fields are the datasets of docs/file-format.md: ``U`` [N, 2] (m), ``R``, ``D`` [N],
``strain``, ``stress`` [N, 3] ([xx, yy, xy] tensor components; 1, MPa), ``stress_zz``,
``von_mises`` [N] (MPa) and ``eps_c1``, ``eps_c2``, ``eps_c3`` [N, 3] (the creep strains of
the two hardening units and the steady unit; creep is deviatoric, ε_zz = −(ε_xx + ε_yy)).
Every function also takes arrays with leading axes ([K, N, ...]).

``SCALARS`` names the scalar quantities the scripts can draw; ``scalar(fields, name)``
computes one from the fields of a frame.
"""

from __future__ import annotations

import numpy as np

from .errors import InputError

COMPONENTS = {"xx": 0, "yy": 1, "xy": 2}
CREEP_UNITS = ("eps_c1", "eps_c2", "eps_c3")

# name -> (description, unit)
SCALARS = {
    "von_mises": ("von Mises stress", "MPa"),
    "U": ("displacement magnitude", "m"),
    "U_x": ("displacement u", "m"),
    "U_y": ("displacement v", "m"),
    "R": ("rotation", "1"),
    "D": ("divergence", "1"),
    **{f"stress_{c}": (f"stress {c}", "MPa") for c in COMPONENTS},
    "stress_zz": ("stress zz", "MPa"),
    **{f"strain_{c}": (f"total strain {c}", "1") for c in COMPONENTS},
    "eps_c": ("equivalent creep strain", "1"),
    **{f"eps_c_{c}": (f"creep strain {c}", "1") for c in COMPONENTS},
}


def von_mises(stress: np.ndarray, stress_zz: np.ndarray | None = None) -> np.ndarray:
    """Von Mises stress of in-plane [..., 3] [xx, yy, xy] stresses and σ_zz (0 when None)."""
    sxx, syy, sxy = stress[..., 0], stress[..., 1], stress[..., 2]
    szz = np.zeros_like(sxx) if stress_zz is None else stress_zz
    return np.sqrt(0.5 * ((sxx - syy) ** 2 + (syy - szz) ** 2 + (szz - sxx) ** 2) + 3.0 * sxy ** 2)


def creep_strain(fields: dict) -> np.ndarray:
    """The creep strain eps_c1 + eps_c2 + eps_c3, [..., 3] [xx, yy, xy]."""
    missing = [n for n in CREEP_UNITS if n not in fields]
    if missing:
        raise InputError(f"the creep strains {', '.join(missing)} were not written "
                         "(output.fields needs eps_c; an elastic run has none)")
    return fields["eps_c1"] + fields["eps_c2"] + fields["eps_c3"]


def creep_eq(fields: dict) -> np.ndarray:
    """Equivalent creep strain sqrt(2/3 ε:ε) of the summed unit strains, with the
    out-of-plane ε_zz = −(ε_xx + ε_yy) of a deviatoric creep strain."""
    e = creep_strain(fields)
    exx, eyy, exy = e[..., 0], e[..., 1], e[..., 2]
    ezz = -(exx + eyy)
    return np.sqrt(2.0 / 3.0 * (exx ** 2 + eyy ** 2 + ezz ** 2 + 2.0 * exy ** 2))


def _need(fields, name, what):
    if name not in fields:
        written = ", ".join(sorted(fields)) or "none"
        raise InputError(f"{what} needs the field {name}, which was not written "
                         f"(fields written: {written})")
    return fields[name]


def scalar(fields: dict, name: str) -> np.ndarray:
    """The scalar quantity `name` (a key of SCALARS) of one frame's fields, [N]."""
    if name not in SCALARS:
        raise InputError(f"unknown field {name!r} (known: {', '.join(SCALARS)})")
    if name == "von_mises":
        if "von_mises" in fields:
            return np.asarray(fields["von_mises"], dtype=float)
        return von_mises(_need(fields, "stress", name), fields.get("stress_zz"))
    if name == "U":
        return np.linalg.norm(_need(fields, "U", name), axis=-1)
    if name in ("U_x", "U_y"):
        return np.asarray(_need(fields, "U", name)[..., "xy".index(name[-1])], dtype=float)
    if name in ("R", "D", "stress_zz"):
        return np.asarray(_need(fields, name, name), dtype=float)
    if name == "eps_c":
        return creep_eq(fields)
    base, comp = name.rsplit("_", 1)
    if base == "eps_c":
        return creep_strain(fields)[..., COMPONENTS[comp]]
    return np.asarray(_need(fields, base, name)[..., COMPONENTS[comp]], dtype=float)
