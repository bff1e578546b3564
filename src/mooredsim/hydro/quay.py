"""A vertical quay wall by the method of images.

A fully reflecting vertical wall along x at a clearance ``gap_m`` from the ship's
starboard side imposes ∂φ/∂n = 0 on the wall plane.  The ship plus its mirror image in
that plane, moving with mirror-symmetric modes, produces a potential that is even about
the wall and therefore satisfies the wall condition exactly (e.g. Newman,
*Marine Hydrodynamics* (1977) §4.11 and van Oortmerssen 1976, "The motions of a moored
ship in waves", MARIN publ. 510, ch. 4, who used it for ships at a quay).

Computational frame: the wall is the plane y = 0, the ship's centreline at
``y_c = B/2 + gap`` (its starboard side faces the wall, as at Berth 3), the image at −y_c.
Capytaine integrates the pressure over both bodies with the mirrored modes, so added mass
and damping are halved.  An incident wave β near a wall comes with its reflection −β:
the two-body generalised force G(β) = F_ship(β) + F_ship(−β) is the force on the ship due
to the incident wave of unit amplitude plus its reflection (G(β) = G(−β); the stored value
is their average).  For β = 0 or π (waves running along the wall) the incident wave alone
already satisfies the wall condition, so G is halved there.  Phases are referred
to the incident wave at the CoG's horizontal position (x = 0, y = y_c), as in open water.
The far-field mean drift is not valid with a wall (the database stores zeros).
"""

from __future__ import annotations

import logging

import numpy as np

from mooredsim.conventions import DOFS

LOG = logging.getLogger("mooredsim.hydro.quay")
_M = np.diag([1.0, -1.0, 1.0])


def _rigid_mode(points: np.ndarray, dof: str, centre: np.ndarray) -> np.ndarray:
    """Displacement field of a unit rigid-body mode at ``points`` (n × 3) about ``centre``."""
    e = {"Surge": 0, "Sway": 1, "Heave": 2, "Roll": 0, "Pitch": 1, "Yaw": 2}[dof]
    v = np.zeros(3)
    v[e] = 1.0
    if dof in ("Surge", "Sway", "Heave"):
        return np.tile(v, (len(points), 1))
    return np.cross(v, points - centre)


def image_body(ship_body, y_c: float, *, with_lid: bool = True):
    """The two-body (ship + image) FloatingBody with mirror-symmetric modes about y = 0."""
    import capytaine as cpt

    hull = ship_body.mesh.translated((0.0, y_c, 0.0))
    two = cpt.ReflectionSymmetricMesh(half=hull, plane="xOz")
    lid = None
    if with_lid and ship_body.lid_mesh is not None:
        lid = cpt.ReflectionSymmetricMesh(half=ship_body.lid_mesh.translated((0.0, y_c, 0.0)), plane="xOz")
    centre = np.asarray(ship_body.center_of_mass, float) + np.array([0.0, y_c, 0.0])
    p = np.asarray(two.faces_centers)
    ship = p[:, 1] > 0
    dofs = {}
    for d in DOFS:
        v = np.empty_like(p)
        v[ship] = _rigid_mode(p[ship], d, centre)
        v[~ship] = (_M @ _rigid_mode((_M @ p[~ship].T).T, d, centre).T).T
        dofs[d] = v
    return cpt.FloatingBody(mesh=two, lid_mesh=lid, dofs=dofs, name="ship_and_image")


def solve_with_quay_wall(sb, omega, beta, *, water_depth, rho, g, gap_m: float, beam_m: float, log=None):
    """Capytaine-shaped dataset (added_mass, radiation_damping, excitation forces) and A∞ with a wall.

    ``sb`` is a :class:`mooredsim.hydro.hull.ShipBody`.  Every β must have its mirror −β
    (mod 2π) in ``beta`` (true for a full-circle grid).
    """
    from mooredsim.hydro.sweep import solve_infinite_frequency, solve_sweep

    log = log or LOG
    if gap_m < 0:
        raise ValueError(f"hydro.quay_wall.gap_m must be ≥ 0, got {gap_m}")
    beta = np.asarray(beta, float)
    mirror = np.mod(-beta, 2 * np.pi)
    idx = [int(np.argmin(np.abs(np.angle(np.exp(1j * (beta - m)))))) for m in mirror]
    if not np.allclose(np.mod(beta[idx], 2 * np.pi), mirror, atol=1e-9):
        raise ValueError("hydro.wave_direction_step_deg: the direction grid must contain −β for every β (quay wall)")
    y_c = beam_m / 2 + gap_m
    log.info("quay wall: image method, wall %.2f m from the ship's side (centreline at %.2f m)", gap_m, y_c)
    body = image_body(sb.body, y_c)
    ds = solve_sweep(body, omega, beta, water_depth=water_depth, rho=rho, g=g, kochin=False, log=log)
    out = ds.copy()
    for name in ("added_mass", "radiation_damping"):
        out[name] = ds[name] / 2
    k = ds["wavenumber"].values.reshape(-1) if "wavenumber" in ds.coords else None
    for name in ("excitation_force", "Froude_Krylov_force", "diffraction_force"):
        v = ds[name]
        # G(β) = F_ship(β) + F_ship(−β): the force for the incident wave plus its reflection.
        # For β = 0, π (waves along the wall) the incident wave alone satisfies the wall
        # condition and G counts it twice: halve.
        self_mirror = np.isclose(np.mod(beta[idx] - beta + np.pi, 2 * np.pi) - np.pi, 0.0) & \
            np.isclose(np.sin(beta), 0.0, atol=1e-9)
        fac = np.where(self_mirror, 0.5, 1.0)
        fshape = [1] * v.ndim
        fshape[v.dims.index("wave_direction")] = len(beta)
        avg = 0.5 * (v.values + v.isel(wave_direction=idx).values) * fac.reshape(fshape)
        if k is not None:
            # refer phases to the incident wave at the CoG (0, y_c): divide by e^{i k y_c sin β}
            shape = [1] * v.ndim
            shape[v.dims.index("omega")] = len(k)
            kk = k.reshape(shape)
            sb_shape = [1] * v.ndim
            sb_shape[v.dims.index("wave_direction")] = len(beta)
            avg = avg * np.exp(-1j * kk * y_c * np.sin(beta).reshape(sb_shape))
        out[name] = (v.dims, avg)
    a_inf = solve_infinite_frequency(image_body(sb.body_no_lid, y_c, with_lid=False),
                                     water_depth=water_depth, rho=rho, g=g) / 2
    return out, a_inf
