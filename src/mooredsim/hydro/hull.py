"""Parametric ship hull, its lid, and the ship's mass properties.

The hull is a wall-sided parametric form (after the classic "box with a rounded bilge
and tapered ends" used in early-design seakeeping studies, e.g. Lewis (ed.), *Principles
of Naval Architecture* Vol. III (SNAME 1989), ch. 8): a parallel middle body whose
section is a rectangle with a circular bilge of radius ``bilge_radius_m``, an entrance
over ``entrance_length_fraction`` × Lpp whose waterline half-breadth falls as
``b(ξ) = B/2 (1 − ξ^p)`` to a vertical stem, and a run over ``run_length_fraction`` × Lpp
whose half-breadth falls to ``transom_width_fraction`` × B/2 at a transom while the
bottom rises (buttock ``d(ξ) = T (1 − (1 − τ) ξ²)``, τ = :data:`TRANSOM_IMMERSION_FRACTION`).
The exponent ``p`` is solved so that the block coefficient of the hull equals
``ship.hull.block_coefficient``: the displacement follows from the mesh (m = ρ ∇).
The midship coefficient of this section is ``1 − (4 − π) r² / (2 B T)``; the configured
``midship_coefficient`` is compared with it and the difference reported (it is not a
free parameter once the bilge radius is fixed).

Frames (docs/conventions.md): the mesh is expressed in the hydrodynamic frame, origin at
the CoG's horizontal position (x = 0 at the CoG, which sits at the LCB), y to port,
z = 0 at the still water line, z up.  ``cog_ship_frame`` is (x from midship, y, z from
the baseline).  The half hull (y ≥ 0, port) is mirrored about xOz.
"""

from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass, field

import numpy as np

from mooredsim import _env  # noqa: F401  (CAPYTAINE_CACHE_DIR before capytaine)

LOG = logging.getLogger("mooredsim.hydro.hull")

#: transom immersion / draught (assumption: a RoPax transom with its edge just immersed;
#: the run's buttocks rise from the keel to 20 % of the draught at the transom).
TRANSOM_IMMERSION_FRACTION = 0.2


@dataclass
class HullForm:
    """Geometry of the parametric hull (SI, metres; x from midship, z = 0 at the waterline)."""

    lpp: float
    beam: float
    draught: float
    bilge_radius: float
    entrance: float
    run: float
    transom: float
    exponent: float = 2.0
    immersion: float = TRANSOM_IMMERSION_FRACTION

    def stations(self, x):
        """Half-breadth ``w`` (m), local draught ``d`` (m) and bilge radius ``r`` (m) at ``x``."""
        x = np.asarray(x, dtype=float)
        L, B, T = self.lpp, self.beam, self.draught
        w = np.full_like(x, B / 2)
        d = np.full_like(x, T)
        x_e = L / 2 - self.entrance * L
        x_r = -L / 2 + self.run * L
        fwd = x > x_e
        xi = np.clip((x[fwd] - x_e) / (self.entrance * L), 0, 1)
        w[fwd] = B / 2 * (1 - xi ** self.exponent)
        aft = x < x_r
        xi = np.clip((x_r - x[aft]) / (self.run * L), 0, 1)
        w[aft] = B / 2 * (1 - (1 - self.transom) * xi ** self.exponent)
        d[aft] = T * (1 - (1 - self.immersion) * xi ** 2)
        r = np.minimum(self.bilge_radius, np.minimum(0.999 * w, 0.999 * d))
        return w, d, r

    def section_area(self, x):
        """Immersed area of the section at ``x`` (m², both sides)."""
        w, d, r = self.stations(x)
        return 2 * (w * d - (1 - np.pi / 4) * r ** 2)

    def volume(self, n: int = 4001) -> float:
        """Displaced volume (m³) by the trapezoidal rule over the section areas."""
        x = np.linspace(-self.lpp / 2, self.lpp / 2, n)
        return float(np.trapezoid(self.section_area(x), x))

    def block_coefficient(self) -> float:
        return self.volume() / (self.lpp * self.beam * self.draught)

    def midship_coefficient(self) -> float:
        return float(self.section_area(np.array([0.0]))[0] / (self.beam * self.draught))

    def half_width_at(self, x, z):
        """Half-breadth of the hull (m) at ``x`` and depth ``z`` (≤ 0), 0 where the hull is above."""
        w, d, r = self.stations(x)
        z = np.broadcast_to(np.asarray(z, float), w.shape)
        y = np.where(z > -d + r, w, 0.0)
        zc = -d + r
        inside = (z <= zc) & (z >= -d)
        dz = np.where(inside, zc - z, 0.0)
        y = np.where(inside, w - r + np.sqrt(np.clip(r ** 2 - dz ** 2, 0, None)), y)
        return np.where(z < -d, 0.0, y)


def solve_hull_form(hull_cfg: dict, lpp: float, beam: float, draught: float) -> HullForm:
    """Hull form of the configured main dimensions whose block coefficient matches the config.

    Bisection on the end-shape exponent ``p`` in [0.05, 20].  Raises ``ValueError`` naming
    ``ship.hull.block_coefficient`` when the target lies outside what the end fractions
    and transom allow.
    """
    base = dict(
        lpp=float(lpp), beam=float(beam), draught=float(draught),
        bilge_radius=float(hull_cfg["bilge_radius_m"]),
        entrance=float(hull_cfg["entrance_length_fraction"]),
        run=float(hull_cfg["run_length_fraction"]),
        transom=float(hull_cfg["transom_width_fraction"]),
    )
    if not (0 < base["entrance"] and 0 < base["run"] and base["entrance"] + base["run"] < 1):
        raise ValueError("ship.hull.entrance_length_fraction and run_length_fraction must be > 0 with a sum < 1")
    if not 0 <= base["transom"] < 1:
        raise ValueError(f"ship.hull.transom_width_fraction must be in [0, 1), got {base['transom']}")
    if not 0 < base["bilge_radius"] < min(beam / 2, draught):
        raise ValueError(f"ship.hull.bilge_radius_m must be in (0, min(B/2, T)), got {base['bilge_radius']}")
    target = float(hull_cfg["block_coefficient"])
    lo, hi = 0.05, 20.0
    cb_lo = HullForm(**base, exponent=lo).block_coefficient()
    cb_hi = HullForm(**base, exponent=hi).block_coefficient()
    if not cb_lo <= target <= cb_hi:
        raise ValueError(
            f"ship.hull.block_coefficient = {target} cannot be reached with these end fractions "
            f"and transom: the parametric hull spans {cb_lo:.3f}–{cb_hi:.3f}")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if HullForm(**base, exponent=mid).block_coefficient() < target:
            lo = mid
        else:
            hi = mid
    return HullForm(**base, exponent=0.5 * (lo + hi))


def _section_contour(form: HullForm, x: float, s: np.ndarray):
    """Points (y, z) of the half-section at ``x`` at fractional girth ``s`` ∈ [0, 1] (keel → waterline)."""
    w, d, r = (float(v[0]) for v in form.stations(np.array([x])))
    l1, l2, l3 = _segment_lengths(w, d, r)
    return _girth_points(w, d, r, np.asarray(s, float) * (l1 + l2 + l3))


def _segment_lengths(w: float, d: float, r: float):
    """Girth lengths (m) of the flat bottom, the bilge arc and the vertical side of a half-section."""
    return max(w - r, 0.0), np.pi * r / 2, max(d - r, 0.0)


def _girth_points(w: float, d: float, r: float, g: np.ndarray):
    """Points (y, z) at girth distance ``g`` (m) from the keel centre of the half-section (w, d, r)."""
    l1, l2, _ = _segment_lengths(w, d, r)
    y = np.empty_like(g)
    z = np.empty_like(g)
    a = g <= l1
    y[a], z[a] = g[a], -d
    b = (g > l1) & (g <= l1 + l2)
    th = (g[b] - l1) / r if r > 0 else np.zeros(np.count_nonzero(b))
    y[b] = w - r + r * np.sin(th)
    z[b] = -d + r - r * np.cos(th)
    c = g > l1 + l2
    y[c], z[c] = w, -d + r + (g[c] - l1 - l2)
    return y, z


#: relative panel density on the bilge arc against the bottom and side (graded spacing)
BILGE_DENSITY = 2.0
#: end clustering of the graded station spacing: panel length at bow and stern is
#: (1 − a) and amidships (1 + a) times the mean (in arc length of the end curves)
END_CLUSTERING = 0.5


def girth_counts(form: HullForm, panels_girth: int) -> tuple[int, int, int]:
    """Panels on (bottom, bilge, side) of every section for the graded spacing.

    Allocated by the midship girth lengths with the bilge weighted by
    :data:`BILGE_DENSITY`; each segment gets at least one panel (at least two on the bilge).
    """
    w, d, r = (float(v[0]) for v in form.stations(np.array([0.0])))
    lengths = np.array(_segment_lengths(w, d, r)) * np.array([1.0, BILGE_DENSITY, 1.0])
    n_min = np.array([1, 2, 1])
    if panels_girth < n_min.sum():
        raise ValueError(f"hydro.mesh.panels_girth = {panels_girth}: the graded spacing needs at least "
                         f"{n_min.sum()} (bottom 1, bilge 2, side 1)")
    n = np.maximum(n_min, np.floor(panels_girth * lengths / lengths.sum()).astype(int))
    while n.sum() < panels_girth:           # largest remainder first
        n[np.argmax(panels_girth * lengths / lengths.sum() - n)] += 1
    while n.sum() > panels_girth:
        n[np.argmax(n - n_min)] -= 1
    return int(n[0]), int(n[1]), int(n[2])


def section_points(form: HullForm, x: float, panels_girth: int, spacing: str = "graded"):
    """``panels_girth + 1`` points (y, z) of the half-section at ``x``, keel centre → waterline.

    ``uniform``: equal girth arc lengths.  ``graded``: the girth split into bottom, bilge
    and side (:func:`girth_counts`); on the bottom the points cluster toward the bilge
    (``g = l₁ sin(πu/2)``), on the bilge arc they are equally spaced in angle, on the
    side they cluster toward the bilge and the waterline (``(1 − cos πu)/2``, cosine
    spacing).  Constant-panel BEM errors concentrate where the velocity varies fastest:
    round the bilge for sway and roll, and at the waterline where the waves are made
    (cosine spacing toward edges and the free surface as in the low-order panel
    discretisations of the WAMIT User Manual, Lee & Newman).  Measured effect on this
    hull: docs/hydro.md, "Mesh convergence".
    """
    if spacing == "uniform":
        return _section_contour(form, x, np.linspace(0, 1, panels_girth + 1))
    if spacing != "graded":
        raise ValueError(f"hydro.mesh.spacing must be 'graded' or 'uniform', got {spacing!r}")
    w, d, r = (float(v[0]) for v in form.stations(np.array([x])))
    l1, l2, l3 = _segment_lengths(w, d, r)
    n1, n2, n3 = girth_counts(form, panels_girth)
    u1 = np.linspace(0, 1, n1 + 1)
    u2 = np.linspace(0, 1, n2 + 1)[1:]
    u3 = np.linspace(0, 1, n3 + 1)[1:]
    g = np.concatenate([l1 * np.sin(0.5 * np.pi * u1), l1 + l2 * u2, l1 + l2 + l3 * 0.5 * (1 - np.cos(np.pi * u3))])
    return _girth_points(w, d, r, g)


def _grid_faces(n_i: int, n_j: int, offset: int = 0) -> np.ndarray:
    """Quad faces of a structured (n_i × n_j) vertex grid, row-major."""
    i, j = np.meshgrid(np.arange(n_i - 1), np.arange(n_j - 1), indexing="ij")
    v0 = offset + i * n_j + j
    return np.stack([v0, v0 + 1, v0 + n_j + 1, v0 + n_j], axis=-1).reshape(-1, 4)


def _stations_x(form: HullForm, n: int, spacing: str = "uniform") -> np.ndarray:
    """Station positions at equal arc length of the waterline and keel-line curves combined.

    The largest panel sets the shortest valid wave (Capytaine's ``minimal_computable_wavelength``);
    spacing by arc length of (x, w(x), d(x)) keeps panels small where the ends curve fast.
    ``graded`` additionally maps the arc-length parameter u through
    ``u − a sin(2πu)/(2π)`` (a = :data:`END_CLUSTERING`): panels (1 − a) × the mean at bow
    and stern, where the pitch and yaw pressures act with the longest lever arm.
    """
    xf = np.linspace(-form.lpp / 2, form.lpp / 2, 20001)
    w, d, _ = form.stations(xf)
    ds = np.sqrt(np.diff(xf) ** 2 + np.diff(w) ** 2 + np.diff(d) ** 2)
    s = np.concatenate([[0.0], np.cumsum(ds)])
    u = np.linspace(0, 1, n + 1)
    if spacing == "graded":
        u = u - END_CLUSTERING * np.sin(2 * np.pi * u) / (2 * np.pi)
    elif spacing != "uniform":
        raise ValueError(f"hydro.mesh.spacing must be 'graded' or 'uniform', got {spacing!r}")
    return np.interp(u * s[-1], s, xf)


def half_hull_arrays(form: HullForm, panels_length: int, panels_girth: int, spacing: str = "uniform"):
    """Vertices and quad faces of the port half hull (including the transom), midship frame.

    ``spacing``: ``uniform`` or ``graded`` (:func:`section_points`, :func:`_stations_x`).
    """
    xs = _stations_x(form, panels_length, spacing)
    pts = []
    for x in xs:
        y, z = section_points(form, x, panels_girth, spacing)
        pts.append(np.column_stack([np.full_like(y, x), y, z]))
    verts = np.concatenate(pts)
    faces = _grid_faces(len(xs), panels_girth + 1)
    # transom: the aft section contour swept to the centreline
    n_tr = max(2, panels_girth // 3)
    y0, z0 = section_points(form, xs[0], panels_girth, spacing)
    tr = []
    for k in range(n_tr + 1):
        f = k / n_tr
        tr.append(np.column_stack([np.full_like(y0, xs[0]), f * y0, z0]))
    tr = np.concatenate(tr)
    tr_faces = _grid_faces(n_tr + 1, panels_girth + 1, offset=len(verts))
    verts = np.concatenate([verts, tr])
    faces = np.concatenate([faces, tr_faces])
    return verts, faces


def half_lid_arrays(form: HullForm, panels_length: int, panels_girth: int, lid_depth: float,
                    spacing: str = "uniform", panels_width: int | None = None):
    """Vertices and faces of the port half of a lid at ``z = −lid_depth`` fitted to the hull.

    The lid spans the stations (``panels_length`` of them, spaced as the hull's) whose local
    draught exceeds ``lid_depth`` by 5 cm; across, ``panels_width`` panels (default
    ``panels_girth // 2``) reach the hull's half-breadth at that depth (its edge touches the hull).
    """
    xs = _stations_x(form, panels_length, spacing)
    _, d, _ = form.stations(xs)
    keep = d > lid_depth + 0.05
    xs = xs[keep]
    if len(xs) < 2:
        raise ValueError(f"hydro.mesh.lid_depth_m = {lid_depth} m is deeper than the hull almost everywhere")
    half = form.half_width_at(xs, -lid_depth)
    n_y = max(2, panels_girth // 2) if panels_width is None else int(panels_width)
    f = np.linspace(0, 1, n_y + 1)
    verts = np.stack([
        np.repeat(xs, len(f)), (half[:, None] * f[None, :]).ravel(), np.full(len(xs) * len(f), -lid_depth)
    ], axis=-1)
    faces = _grid_faces(len(xs), len(f))
    return verts, faces


@dataclass
class ShipBody:
    """The ship as the panel code sees it, with its mass properties (SI).

    ``body`` is a Capytaine FloatingBody in the hydrodynamic frame (origin at the CoG's
    horizontal position, z = 0 at the waterline), rotation centre at the CoG.
    """

    body: object
    body_no_lid: object
    mass: float
    cog: np.ndarray                 # hydrodynamic frame (x = y = 0, z = KG − T)
    cog_ship_frame: np.ndarray      # x from midship, y, z from the baseline
    inertia_matrix: np.ndarray      # 6 × 6 about the CoG
    KG: float
    GM: float
    KB: float
    BM: float
    volume: float
    n_panels: int
    n_lid_panels: int
    mesh_hash: str
    omega_mesh_limit: float         # rad/s, highest frequency the panels resolve
    info: dict = field(default_factory=dict)


def _orient_outward(verts: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Flip faces so that normals point out of the hull (signed volume of the closed half > 0)."""
    import capytaine as cpt

    m = cpt.Mesh(verts, faces, auto_check=False)
    # signed volume by the divergence theorem with the field (0, 0, z): V = ∮ z n_z dS (the open
    # waterplane at z = 0 contributes nothing)
    vol = np.sum(m.faces_centers[:, 2] * m.faces_normals[:, 2] * m.faces_areas)
    return faces if vol > 0 else faces[:, ::-1]


def mesh_hash(verts: np.ndarray, faces: np.ndarray) -> str:
    """SHA-256 (first 16 hex digits) of the vertex and face arrays."""
    h = hashlib.sha256()
    h.update(np.ascontiguousarray(np.round(verts, 9)).tobytes())
    h.update(np.ascontiguousarray(faces).tobytes())
    return h.hexdigest()[:16]


def build_ship_body(ship: dict, hydro: dict, constants: dict) -> ShipBody:
    """Mesh the ship and give it its real mass properties.

    Parameters
    ----------
    ship, hydro, constants:
        The ``ship``, ``hydro`` and ``constants`` sections of the configuration.

    Mass = ρ ∇ (mesh); CoG at the centre of buoyancy horizontally (LCB, y = 0) and at
    ``KG = KB + BM − GM`` from the mesh hydrostatics (``ship.gm_m``); inertia
    ``diag(m, m, m, m k_roll², m k_pitch², m k_yaw²)`` about the CoG from
    ``ship.radii_of_gyration_m`` (products of inertia neglected).
    """
    import capytaine as cpt

    rho = float(constants["rho_kg_m3"])
    mesh_cfg = hydro["mesh"]
    lid_depth = float(mesh_cfg["lid_depth_m"])
    hull_cfg = ship.get("hull", {}) or {}
    info: dict = {}
    if hull_cfg.get("mesh_file"):
        full = cpt.load_mesh(hull_cfg["mesh_file"])
        hull_mesh = full.immersed_part() if hasattr(full, "immersed_part") else full
        lid_mesh = hull_mesh.generate_lid(z=-lid_depth)
        mesh_verts, mesh_faces = hull_mesh.vertices, hull_mesh.faces
        symmetric = False
        info["mesh_source"] = str(hull_cfg["mesh_file"])
    else:
        form = solve_hull_form(hull_cfg, ship["lpp_m"], ship["beam_m"], ship["draught_m"])
        n_l, n_g = int(mesh_cfg["panels_length"]), int(mesh_cfg["panels_girth"])
        if n_l < 4 or n_g < 3:
            raise ValueError(f"hydro.mesh.panels_length ≥ 4 and panels_girth ≥ 3 required, got {n_l}, {n_g}")
        spacing = str(mesh_cfg.get("spacing", "uniform"))
        hv, hf = half_hull_arrays(form, n_l, n_g, spacing)
        lid_l = int(mesh_cfg.get("lid_panels_length") or n_l)
        lid_w = mesh_cfg.get("lid_panels_width")
        if lid_l < 2 or (lid_w is not None and int(lid_w) < 1):
            raise ValueError(f"hydro.mesh.lid_panels_length must be >= 2 and lid_panels_width >= 1, "
                             f"got {lid_l}, {lid_w}")
        lv, lf = half_lid_arrays(form, lid_l, n_g, lid_depth, spacing, None if lid_w is None else int(lid_w))
        hf = _orient_outward(hv, hf)
        symmetric = True
        mesh_verts, mesh_faces = hv, hf
        info.update(hull_exponent=form.exponent, block_coefficient=form.block_coefficient(),
                    midship_coefficient_mesh=form.midship_coefficient(),
                    midship_coefficient_config=float(hull_cfg.get("midship_coefficient", np.nan)),
                    mesh_source="parametric")
    # provisional body in the midship frame, for the hydrostatics
    if symmetric:
        half = cpt.Mesh(hv, hf, auto_check=False)
        hull_mesh = cpt.ReflectionSymmetricMesh(half=half, plane="xOz")
        lid_mesh = cpt.ReflectionSymmetricMesh(half=cpt.Mesh(lv, lf, auto_check=False), plane="xOz")
    tmp = cpt.FloatingBody(mesh=hull_mesh, dofs=cpt.rigid_body_dofs(rotation_center=np.zeros(3)))
    volume = float(tmp.disp_volume)
    if not volume > 0:
        raise ValueError("hull mesh has no displaced volume (normals inward or mesh above the water line)")
    cob = np.asarray(tmp.center_of_buoyancy, dtype=float)
    draught = float(ship["draught_m"]) if not hull_cfg.get("mesh_file") else float(-hull_mesh.vertices[:, 2].min())
    BM = float(tmp.transversal_metacentric_radius)
    KB = draught + cob[2]
    GM = float(ship["gm_m"])
    KG = KB + BM - GM
    x_lcb = cob[0]
    shift = np.array([-x_lcb, 0.0, 0.0])
    hull_mesh = hull_mesh.translated(shift)
    lid_mesh = lid_mesh.translated(shift)
    cog = np.array([0.0, 0.0, KG - draught])
    mass = rho * volume
    k = ship["radii_of_gyration_m"]
    inertia = np.diag([mass, mass, mass, mass * float(k["roll"]) ** 2,
                       mass * float(k["pitch"]) ** 2, mass * float(k["yaw"]) ** 2])
    dofs = cpt.rigid_body_dofs(rotation_center=cog)
    body = cpt.FloatingBody(mesh=hull_mesh, lid_mesh=lid_mesh, dofs=dofs, center_of_mass=cog, mass=mass, name="ship")
    body_no_lid = cpt.FloatingBody(mesh=hull_mesh, dofs=cpt.rigid_body_dofs(rotation_center=cog),
                                   center_of_mass=cog, mass=mass, name="ship")
    n_panels = int(hull_mesh.nb_faces)
    n_lid = int(lid_mesh.nb_faces) if lid_mesh is not None else 0
    # Capytaine's criterion: wavelength ≥ 8 × the largest panel radius of the hull (the lid's
    # panels only suppress the irregular frequencies); deep-water dispersion
    lam_min = float(body_no_lid.minimal_computable_wavelength)
    g = float(constants.get("g_m_s2", 9.81))
    omega_limit = float(np.sqrt(2 * np.pi * g / lam_min))
    LOG.info("hull: %d panels + %d lid panels, displacement %.4g kg, KG %.3f m, GM %.3f m, BM %.3f m",
             n_panels, n_lid, mass, KG, GM, BM)
    return ShipBody(
        body=body, body_no_lid=body_no_lid, mass=mass, cog=cog,
        cog_ship_frame=np.array([x_lcb, 0.0, KG]), inertia_matrix=inertia, KG=KG, GM=GM, KB=KB, BM=BM,
        volume=volume, n_panels=n_panels, n_lid_panels=n_lid,
        mesh_hash=mesh_hash(np.asarray(mesh_verts), np.asarray(mesh_faces)), omega_mesh_limit=omega_limit,
        info=info,
    )
