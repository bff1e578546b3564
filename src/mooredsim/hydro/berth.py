"""The berth structure in the panel model: fixed caissons beside the ship, and a damping lid.

**Caissons.** The pier's caissons (``berth.pier.caissons_table``) are bottom-mounted,
surface-piercing rectangular columns: four vertical walls from the still water line to
the seabed (no bottom face: the seabed is a boundary of the finite-depth Green
function), panelled by :func:`caisson_arrays`.  They join the ship in one Capytaine
``Multibody`` as a body with **no** degrees of freedom: the radiation problems move the
ship only (the caisson walls keep ∂φ/∂n = 0), the diffraction problems scatter the
incident wave by ship and caissons together, and the forces are integrated over the
ship's hull only.  Positions in the hydrodynamic frame (origin at the CoG's horizontal
position, axes of the berth frame ``E`` at rest): the ship lies as the mooring layout
puts it (:mod:`mooredsim.mooring.layout`: starboard side on the outermost fender face,
``y_G = max(face_y_m) + B/2``, ``x_G = ship.midship_x_m + LCB``), so a caisson at
berth ``(x, y)`` is at ``(x − x_G, y − y_G)``.  There is no port/starboard symmetry: the
full hull mesh is solved.

**Damping lid** (gap resonance).  The narrow fluid gap between the hull and a caisson face
has sharp piston and sloshing resonances in potential flow, with free-surface
amplitudes far above what real (viscous, separating) gap flows show.  Chen's damping lid
(X.-B. Chen 2005, "Hydrodynamic analysis for offshore LNG terminals", 2nd Int. Workshop
on Applied Offshore Hydrodynamics, Rio de Janeiro; equivalent to the free-surface patch of
Newman 2003, "Application of generalized modes for the simulation of free surface patches
in multiple body interactions", WAMIT Consortium report, and used by Pauw, Huijsmans &
Voogt 2007, OMAE2007-29374) replaces the free-surface condition on the gap's free
surface S_d by a dissipative one.  With Capytaine's e^{-iωt} and ν = ω²/g:

    ∂φ/∂z − ν (1 + iε) φ = 0   on S_d,

i.e. a Rayleigh pressure ρ ε ω φ in Bernoulli's equation (ε > 0 dissipates energy; ε = 0
is the ordinary free surface).  Capytaine 3.0 has no such option, so the sweep of this
module builds Capytaine's influence matrices (the engine of its ``BEMSolver``) on the
hull, the caissons, their irregular-frequency lids **and** source panels on S_d at z = 0,
and solves the system itself.  The ship's and caissons' Green function satisfies the
undamped condition, so on S_d only the sheet's own jump remains: a source sheet on z = 0
coincides with its free-surface image, and just below it (the fluid side)
(∂_z − ν) φ = −σ_d (Capytaine's matrices give +0.993…+0.999 on the diagonal and ≤ 0.5 %
off it for the side the panel normal points to, z > 0: the fluid side is its negative).
The rows of S_d read

    σ_d + iεν (S σ)_d = −iεν φ_I      (φ_I: the incident wave; 0 for radiation),

which gives σ_d = 0, i.e. Capytaine's own solution, when ε = 0.  The lid covers, for each
caisson, the free surface between its face and the hull's waterline over the length
where both are present.
"""

from __future__ import annotations

import logging
import time

import numpy as np
import xarray as xr

from mooredsim import _env  # noqa: F401
from mooredsim.conventions import DOFS
from mooredsim.io.logs import Progress

LOG = logging.getLogger("mooredsim.hydro.berth")

SHIP = "ship"
STRUCTURE = "caissons"


# --- geometry ---------------------------------------------------------------------------

def ship_position(berth_geometry: dict, cog_x_from_midship: float, beam: float) -> tuple[float, float]:
    """(x_G, y_G) of the CoG in the berth frame (the mooring layout's rest position)."""
    x_g = float(berth_geometry.get("midship_x_m", 0.0)) + float(cog_x_from_midship)
    y_g = float(berth_geometry["fender_face_y_m"]) + 0.5 * float(beam)
    return x_g, y_g


def caissons_in_hydro_frame(caissons: list[dict], x_g: float, y_g: float) -> list[dict]:
    """The caisson rows (berth frame) as rectangles in the hydrodynamic frame.

    Each row needs ``caisson``, ``x_start_m``, ``x_end_m``, ``y_face_m``, ``y_back_m``;
    raises ``ValueError`` naming the row when a rectangle is empty or its face is not the
    side toward the ship (y_face > y_back: the pier lies at −y of the berthing line).
    """
    out = []
    for r in caissons:
        name = str(r.get("caisson", "?"))
        x0, x1 = float(r["x_start_m"]) - x_g, float(r["x_end_m"]) - x_g
        yf, yb = float(r["y_face_m"]) - y_g, float(r["y_back_m"]) - y_g
        if not x1 > x0:
            raise ValueError(f"berth.pier.caissons_table[{name}]: x_end_m must exceed x_start_m")
        if not yf > yb:
            raise ValueError(f"berth.pier.caissons_table[{name}]: y_face_m ({r['y_face_m']}) must exceed "
                             f"y_back_m ({r['y_back_m']}): the face is the side toward the ship")
        out.append({"caisson": name, "x0": x0, "x1": x1, "y_face": yf, "y_back": yb})
    return out


def _grid(n_u: int, n_v: int, offset: int = 0) -> np.ndarray:
    i, j = np.meshgrid(np.arange(n_u), np.arange(n_v), indexing="ij")
    v0 = offset + i * (n_v + 1) + j
    return np.stack([v0, v0 + n_v + 1, v0 + n_v + 2, v0 + 1], axis=-1).reshape(-1, 4)


def depth_nodes(depth: float, panel_size: float) -> np.ndarray:
    """z nodes 0 … −depth, cosine-clustered toward the free surface.

    z = −h (1 − cos(πu/2)); n = ⌈π h / (2 p)⌉ panels, so the deepest panel is about
    ``panel_size`` p tall and the top one p π / (4 n) ≈ p²/h: the pressure varies fastest
    near the free surface (cosh k(z + h) at short waves).
    """
    n = max(2, int(np.ceil(np.pi * depth / (2 * panel_size))))
    u = np.linspace(0, 1, n + 1)
    return -depth * (1 - np.cos(0.5 * np.pi * u))


def _wall(p0, p1, z_nodes, panel_size, offset):
    """A vertical wall from (x, y) p0 to p1, all z nodes: vertices and faces."""
    length = float(np.hypot(p1[0] - p0[0], p1[1] - p0[1]))
    n = max(1, int(np.ceil(length / panel_size)))
    s = np.linspace(0, 1, n + 1)
    xy = np.asarray(p0)[None, :] + s[:, None] * (np.asarray(p1) - np.asarray(p0))[None, :]
    v = np.array([[x, y, z] for (x, y) in xy for z in z_nodes])
    return v, _grid(n, len(z_nodes) - 1, offset)


def caisson_arrays(rect: dict, depth: float, panel_size: float):
    """Vertices and faces of one caisson's four walls, normals out of the caisson."""
    import capytaine as cpt

    x0, x1, yf, yb = rect["x0"], rect["x1"], rect["y_face"], rect["y_back"]
    zn = depth_nodes(depth, panel_size)
    corners = [(x0, yf), (x1, yf), (x1, yb), (x0, yb), (x0, yf)]
    verts, faces = [], []
    off = 0
    for a, b in zip(corners[:-1], corners[1:]):
        v, f = _wall(a, b, zn, panel_size, off)
        verts.append(v)
        faces.append(f)
        off += len(v)
    verts, faces = np.concatenate(verts), np.concatenate(faces)
    m = cpt.Mesh(verts, faces, auto_check=False)
    centre = np.array([0.5 * (x0 + x1), 0.5 * (yf + yb)])
    out = np.sum((m.faces_centers[:, :2] - centre) * m.faces_normals[:, :2], axis=1)
    faces = np.where((out < 0)[:, None], faces[:, ::-1], faces)
    return verts, faces


def caisson_lid_arrays(rect: dict, lid_depth: float, panel_size: float):
    """An interior lid of one caisson at z = −lid_depth (irregular frequencies of the column)."""
    nx = max(1, int(np.ceil((rect["x1"] - rect["x0"]) / panel_size)))
    ny = max(1, int(np.ceil((rect["y_face"] - rect["y_back"]) / panel_size)))
    xs = np.linspace(rect["x0"], rect["x1"], nx + 1)
    ys = np.linspace(rect["y_back"], rect["y_face"], ny + 1)
    v = np.array([[x, y, -lid_depth] for x in xs for y in ys])
    return v, _grid(nx, ny)


def hull_waterline(mesh) -> tuple[np.ndarray, np.ndarray]:
    """(x, half-breadth) of the hull's waterline from the mesh vertices at z ≈ 0 (sorted by x)."""
    v = np.asarray(mesh.merged().vertices if hasattr(mesh, "merged") else mesh.vertices)
    wl = v[np.abs(v[:, 2]) < 1e-6]
    if len(wl) < 2:
        raise ValueError("the hull mesh has no vertices on the still water line: cannot place the damping lid")
    xs = np.unique(np.round(wl[:, 0], 6))
    w = np.array([np.abs(wl[np.isclose(wl[:, 0], x, atol=1e-5), 1]).max() for x in xs])
    return xs, w


def damping_lid_arrays(rects: list[dict], wl_x: np.ndarray, wl_w: np.ndarray, panel_size: float):
    """Free-surface panels (z = 0, normals up) between each caisson face and the hull's side.

    For each caisson: stations every ≤ ``panel_size`` over the caisson's x range where the
    hull's waterline exists; across, from the face (y_face < 0) to the starboard waterline
    y = −w(x), ⌈max width / panel_size⌉ panels.  Raises ``ValueError`` when the hull
    reaches the caisson face (no gap).
    """
    verts, faces, off = [], [], 0
    for r in rects:
        a, b = max(r["x0"], wl_x[0]), min(r["x1"], wl_x[-1])
        if b <= a:
            continue
        nx = max(1, int(np.ceil((b - a) / panel_size)))
        xs = np.linspace(a, b, nx + 1)
        y_hull = -np.interp(xs, wl_x, wl_w)
        width = y_hull - r["y_face"]
        if np.any(width <= 0):
            raise ValueError(f"caisson {r['caisson']}: the hull reaches its face (gap {width.min():.3f} m)")
        ny = max(1, int(np.ceil(width.max() / panel_size)))
        f = np.linspace(0, 1, ny + 1)
        v = np.array([[x, r["y_face"] + fi * wd, 0.0] for x, wd in zip(xs, width) for fi in f])
        verts.append(v)
        faces.append(_grid(nx, ny, off))
        off += len(v)
    if not verts:
        return np.zeros((0, 3)), np.zeros((0, 4), int)
    verts, faces = np.concatenate(verts), np.concatenate(faces)
    # orient normals up (+z)
    e1 = verts[faces[:, 1]] - verts[faces[:, 0]]
    e2 = verts[faces[:, 3]] - verts[faces[:, 0]]
    up = np.cross(e1, e2)[:, 2] > 0
    faces = np.where(up[:, None], faces, faces[:, ::-1])
    return verts, faces


def min_gap(rects: list[dict], wl_x: np.ndarray, wl_w: np.ndarray) -> float:
    """Smallest clearance (m) between the hull's waterline and a caisson face alongside it."""
    g = np.inf
    for r in rects:
        xs = wl_x[(wl_x >= r["x0"]) & (wl_x <= r["x1"])]
        if len(xs):
            g = min(g, float(np.min(-np.interp(xs, wl_x, wl_w) - r["y_face"])))
    return g


# --- the model --------------------------------------------------------------------------

class BerthModel:
    """Ship + fixed caissons (+ damping lid) as solved by :func:`solve_berth_sweep`.

    ``bodies[True]`` / ``bodies[False]``: the Capytaine Multibody with / without the
    irregular-frequency lids (ship and caissons); ``patch``: the damping-lid mesh (or None).
    """

    def __init__(self, sb, rects: list[dict], *, depth: float, panel_size: float, epsilon: float,
                 lid_depth: float, lid_panel_size: float | None = None):
        import capytaine as cpt

        if epsilon < 0:
            raise ValueError(f"hydro.caissons.damping_lid_epsilon must be >= 0, got {epsilon}")
        if not panel_size > 0:
            raise ValueError(f"hydro.caissons.panel_size_m must be > 0, got {panel_size}")
        self.rects = rects
        self.epsilon = float(epsilon)
        cv, cf, lv, lf = [], [], [], []
        off = loff = 0
        for r in rects:
            v, f = caisson_arrays(r, depth, panel_size)
            cv.append(v)
            cf.append(f + off)
            off += len(v)
            v, f = caisson_lid_arrays(r, lid_depth, panel_size)
            lv.append(v)
            lf.append(f + loff)
            loff += len(v)
        walls = cpt.Mesh(np.concatenate(cv), np.concatenate(cf), auto_check=False, name="caisson_walls")
        clid = cpt.Mesh(np.concatenate(lv), np.concatenate(lf), auto_check=False, name="caisson_lids")
        hull = sb.body.mesh.merged() if hasattr(sb.body.mesh, "merged") else sb.body.mesh
        lid = sb.body.lid_mesh.merged() if hasattr(sb.body.lid_mesh, "merged") else sb.body.lid_mesh
        dofs = cpt.rigid_body_dofs(rotation_center=np.asarray(sb.cog, float))
        self.bodies = {}
        for with_lid in (True, False):
            ship = cpt.FloatingBody(mesh=hull, lid_mesh=lid if with_lid else None, dofs=dofs, name=SHIP)
            fixed = cpt.FloatingBody(mesh=walls, lid_mesh=clid if with_lid else None, dofs={}, name=STRUCTURE)
            self.bodies[with_lid] = cpt.Multibody([ship, fixed])
        self.n_ship_panels = int(hull.nb_faces)
        self.n_caisson_panels = int(walls.nb_faces)
        self.n_caisson_lid_panels = int(clid.nb_faces)
        wl_x, wl_w = hull_waterline(hull)
        self.gap_m = min_gap(rects, wl_x, wl_w)
        self.patch = None
        if self.epsilon > 0:
            pv, pf = damping_lid_arrays(rects, wl_x, wl_w, lid_panel_size or panel_size)
            if len(pf):
                self.patch = cpt.Mesh(pv, pf, auto_check=False, name="damping_lid")
        self.n_patch_panels = 0 if self.patch is None else int(self.patch.nb_faces)
        fb = self.bodies[False].as_FloatingBody
        w = []
        for name in self.dof_names():
            d = fb.dofs[name]
            d = d.evaluate_motion(fb.mesh) if hasattr(d, "evaluate_motion") else np.asarray(d)
            w.append(-np.sum(d * fb.mesh.faces_normals, axis=1) * fb.mesh.faces_areas)
        #: generalised-force weights: F_d = Σ_faces W[d] p (hull and caisson faces; 0 on the caissons)
        self.weights = np.array(w)
        self.omega_mesh_limit_caissons = float(np.sqrt(2 * np.pi * 9.81 / walls.faces_radiuses.max() / 8))

    def dof_names(self) -> list[str]:
        return [f"{SHIP}__{d}" for d in DOFS]


def _solve_frequency(model: BerthModel, omega: float, beta: np.ndarray, *, lid: bool, depth: float,
                     rho: float, g: float, engine, diffraction: bool = True):
    """Added mass, damping (6 × 6, radiating × influenced) and excitation (β × 6) at one ω."""
    import capytaine as cpt
    from capytaine.bem.airy_waves import airy_waves_potential
    from scipy.linalg import lu_factor, lu_solve

    fb = model.bodies[lid].as_FloatingBody
    names = model.dof_names()
    rad = [cpt.RadiationProblem(body=fb, radiating_dof=d, omega=omega, water_depth=depth, rho=rho, g=g)
           for d in names]
    dif = [cpt.DiffractionProblem(body=fb, wave_direction=float(b), omega=omega, water_depth=depth, rho=rho, g=g)
           for b in beta] if diffraction else []
    k = float(rad[0].wavenumber)
    mesh = fb.mesh_including_lid
    n0 = mesh.nb_faces
    eps = model.epsilon
    patch = model.patch if eps > 0 else None
    full = mesh if patch is None else mesh.join_meshes(patch)
    S, K = engine.build_matrices(full, full, free_surface=0.0, water_depth=depth, wavenumber=k,
                                 adjoint_double_layer=True, diagonal_term_in_double_layer=True)
    S, K = np.asarray(S), np.asarray(K)
    nu = omega ** 2 / g
    A = K.astype(complex)
    rhs = np.zeros((full.nb_faces, len(rad) + len(dif)), complex)
    for j, pb in enumerate(rad + dif):
        rhs[:n0, j] = pb.boundary_condition
    if patch is not None:
        # rows of S_d: (∂_z − ν) φ = −σ_d on the fluid side (below the sheet), so
        # ∂_z φ − ν(1 + iε) φ = 0 reads  σ_d + iεν (S σ)_d = −iεν φ_I
        A[n0:, :] = 1j * eps * nu * S[n0:, :]
        A[n0:, n0:] += np.eye(full.nb_faces - n0)
        for j, pb in enumerate(dif):
            rhs[n0:, len(rad) + j] = -1j * eps * nu * airy_waves_potential(patch.faces_centers, pb)
    sol = lu_solve(lu_factor(A, check_finite=False), rhs, check_finite=False)
    phi = S[:n0][fb.hull_mask] @ sol
    pressure = 1j * omega * rho * phi
    forces = (model.weights @ pressure).T      # (problem, influenced dof)
    fr = forces[:len(rad)]               # (radiating, influenced)
    am, bd = np.real(fr) / omega ** 2, np.imag(fr) / omega
    if not diffraction:
        return am, bd, None, None, k
    fd = forces[len(rad):]               # (beta, influenced)
    centres = fb.mesh.faces_centers
    fk = np.array([model.weights @ (1j * omega * rho * airy_waves_potential(centres, pb)) for pb in dif])
    return am, bd, fd, fk, k


def solve_berth_sweep(model: BerthModel, omega, wave_direction, *, water_depth: float, rho: float, g: float,
                      omega_lid: float = 0.0, diffraction: bool = True, log: logging.Logger | None = None):
    """The sweep of ship + caissons (+ damping lid): a Capytaine-shaped Dataset (dofs named as the ship's).

    Variables added_mass, radiation_damping (omega, radiating_dof, influenced_dof),
    diffraction_force, Froude_Krylov_force, excitation_force (omega, wave_direction,
    influenced_dof); coordinates wavenumber and green_water_depth.  The irregular-frequency
    lids (hull and caissons) are used at ω ≥ ``omega_lid``.  Finite depth with the fortran
    Prony decomposition everywhere.  Raises ``RuntimeError`` at the first non-finite value.
    """
    import capytaine as cpt

    from mooredsim.hydro.sweep import check_omega

    log = log or LOG
    omega = check_omega(omega)
    beta = np.asarray(wave_direction, float)
    engine = cpt.BEMSolver(green_function=cpt.Delhommeau(finite_depth_prony_decomposition_method="fortran")).engine
    n = len(omega)
    A = np.zeros((n, 6, 6))
    B = np.zeros((n, 6, 6))
    FD = np.zeros((n, len(beta), 6), complex)
    FK = np.zeros((n, len(beta), 6), complex)
    kk = np.zeros(n)
    prog = Progress(n, "capytaine sweep with caissons (frequencies)", log)
    t0 = time.perf_counter()
    for i, w in enumerate(omega):
        a, b, fd, fk, k = _solve_frequency(model, float(w), beta, lid=bool(w >= omega_lid), depth=water_depth,
                                           rho=rho, g=g, engine=engine, diffraction=diffraction)
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))) or (
                diffraction and not (np.all(np.isfinite(fd)) and np.all(np.isfinite(fk)))):
            raise RuntimeError(f"caisson sweep: non-finite coefficients at omega = {w:.4f} rad/s")
        A[i], B[i], kk[i] = a, b, k
        if diffraction:
            FD[i], FK[i] = fd, fk
        prog.step(1)
    log.info("caisson sweep of %d frequencies × %d directions: %.1f s", n, len(beta), time.perf_counter() - t0)
    dofs = list(DOFS)
    coords = {"omega": omega, "radiating_dof": dofs, "influenced_dof": dofs, "wave_direction": beta,
              "wavenumber": ("omega", kk), "green_water_depth": ("omega", np.full(n, float(water_depth)))}
    ds = xr.Dataset(coords=coords)
    ds["added_mass"] = (("omega", "radiating_dof", "influenced_dof"), A)
    ds["radiation_damping"] = (("omega", "radiating_dof", "influenced_dof"), B)
    if diffraction:
        ds["diffraction_force"] = (("omega", "wave_direction", "influenced_dof"), FD)
        ds["Froude_Krylov_force"] = (("omega", "wave_direction", "influenced_dof"), FK)
        ds["excitation_force"] = (("omega", "wave_direction", "influenced_dof"), FD + FK)
    return ds


def solve_berth_infinite_frequency(model: BerthModel, *, water_depth: float, rho: float, g: float) -> xr.DataArray:
    """A∞ of the ship beside the caissons: ω = ∞ (φ = 0 on the free surface, so the damping
    lid plays no part), no irregular-frequency lids, Capytaine's default Green function."""
    import capytaine as cpt

    solver = cpt.BEMSolver(green_function=cpt.Delhommeau())
    body = model.bodies[False]
    coords = {"omega": [np.inf], "radiating_dof": model.dof_names(), "water_depth": [float(water_depth)],
              "rho": [float(rho)], "g": [float(g)]}
    ds = solver.fill_dataset(xr.Dataset(coords=coords), body, progress_bar=False, _check_wavelength=False)
    a = ds["added_mass"].squeeze(drop=True).sel(radiating_dof=model.dof_names(), influenced_dof=model.dof_names())
    a = xr.DataArray(a.values, dims=["radiating_dof", "influenced_dof"],
                     coords={"radiating_dof": list(DOFS), "influenced_dof": list(DOFS)})
    if not np.all(np.isfinite(a.values)):
        raise RuntimeError("caisson model: infinite-frequency added mass contains NaN")
    return a


def berth_geometry(cfg: dict) -> dict:
    """What the caisson model needs from a validated configuration, as plain values.

    ``{"caissons": [rows of berth.pier.caissons_table], "fender_face_y_m": max(face_y_m)
    of berth.fenders_table, "midship_x_m": ship.midship_x_m}``.  A ``cfg["berth"]`` that
    already holds ``caissons`` and ``fender_face_y_m`` (the workflow's sweep rule passes
    them so that editing the tables reruns the sweep) is used as is.
    """
    from mooredsim.config.tables import table

    berth = cfg["berth"]
    if "caissons" in berth and "fender_face_y_m" in berth:
        caissons, face = list(berth["caissons"]), float(berth["fender_face_y_m"])
    else:
        df = table(cfg, "berth", "pier", "caissons_table")
        caissons = [{c: (str(r[c]) if c == "caisson" else float(r[c])) for c in
                     ("caisson", "x_start_m", "x_end_m", "y_face_m", "y_back_m")} for _, r in df.iterrows()]
        face = float(table(cfg, "berth", "fenders_table")["face_y_m"].max())
    return {"caissons": caissons, "fender_face_y_m": face,
            "midship_x_m": float(berth.get("midship_x_m", cfg["ship"].get("midship_x_m", 0.0)))}


def build_berth_model(cfg: dict, sb, depth: float) -> BerthModel:
    """The :class:`BerthModel` of ``cfg`` (``hydro.caissons``, the berth tables) around the ship ``sb``."""
    hydro = cfg["hydro"]
    cc = hydro.get("caissons", {}) or {}
    geo = berth_geometry(cfg)
    x_g, y_g = ship_position(geo, float(sb.cog_ship_frame[0]), float(cfg["ship"]["beam_m"]))
    rects = caissons_in_hydro_frame(geo["caissons"], x_g, y_g)
    return BerthModel(sb, rects, depth=depth, panel_size=float(cc.get("panel_size_m", 3.0)),
                      epsilon=float(cc.get("damping_lid_epsilon", 0.0)),
                      lid_depth=float(hydro["mesh"]["lid_depth_m"]))
