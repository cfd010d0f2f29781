"""Contact geometry builders (plain numpy, build time only).

Master surfaces are point sets with a tributary area per point (the A of eq 21).
Slave surfaces are convex planar polygons (`PolySurface`), all in the owning body's frame (m).
"""
from typing import NamedTuple

import numpy as np

TAG_PLATE, TAG_STOP, TAG_RAIL = 0, 1, 2
N_TAGS = 3


class PolySurface(NamedTuple):
    verts: np.ndarray    # (nv,3) float, body frame (m)
    polys: np.ndarray    # (np,4) int vertex indices, counter-clockwise about the normal; col 3 = -1 -> triangle
    normals: np.ndarray  # (np,3) float, outward unit normals
    tags: np.ndarray     # (np,) int, TAG_PLATE / TAG_STOP / TAG_RAIL


def wheel_points(radius, width, n_circ, n_width, arc=None):
    """Points on a cylinder tread (spin axis = body y) and their tributary areas.

    Point (i, j): phi_i = 2 pi i / n_circ, y_j = -width/2 + (j + 1/2) width / n_width,
    p = (radius cos phi_i, y_j, radius sin phi_i). A = (2 pi radius / n_circ) (width / n_width) (m^2).
    arc (rad, optional): keep only the rings within arc/2 of the bottom (phi = -pi/2), the lower
    arc for spatial points (kernel module docstring); the same spacing and areas.
    Returns pts (n*n_width, 3), area (n*n_width,) with n = n_circ or the rings kept.
    """
    phi = 2.0 * np.pi * np.arange(n_circ) / n_circ
    if arc is not None:
        off = np.abs((phi + 0.5 * np.pi + np.pi) % (2.0 * np.pi) - np.pi)   # angle from the bottom
        phi = phi[off <= 0.5 * arc + 1e-9]
    y = -0.5 * width + (np.arange(n_width) + 0.5) * width / n_width
    P, Y = np.meshgrid(phi, y, indexing="ij")
    pts = np.stack([radius * np.cos(P), Y, radius * np.sin(P)], axis=-1).reshape(-1, 3)
    area = np.full(len(pts), 2.0 * np.pi * radius / n_circ * width / n_width)
    return pts, area


def wheel_tread(radius, width, n_circ, n_width, arc=None):
    """Tread strips (kernel module docstring "Tread strips") of a wheel_points tread.

    Each point carries the strip of tread of arc length 2h = 2 pi radius / n_circ around it.
    The search points sit radially outside the tread by h (radius + h) so the search claims
    every strip that can touch (its tread point up to |g| h <= h above a surface);
    shift = -h (cos phi, 0, sin phi) is the offset from a search point back in to its tread
    point. Returns dict(points (search, radius + h), area (tributary, as wheel_points), shift,
    half = h).
    """
    h = np.pi * radius / n_circ
    pts, area = wheel_points(radius, width, n_circ, n_width, arc)
    rad = pts.copy()
    rad[:, 1] = 0.0
    rad /= np.linalg.norm(rad, axis=1)[:, None]
    return dict(points=pts + h * rad, area=area, shift=-h * rad, half=h)


def cross3(a, b):
    """a x b of two 3-vectors (np.cross's arithmetic, without its per-call overhead: build
    time is dominated by these small products)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _newell(v):
    """Polygon normal (unnormalised) by Newell's method; v (k,3)."""
    n = np.zeros(3)
    for a, b in zip(v, np.roll(v, -1, axis=0)):
        n += cross3(a, b)
    return n


def make_surface(verts, polys, normals, tags):
    """Validate and orient polygons counter-clockwise about their given outward normal."""
    verts = np.asarray(verts, float).reshape(-1, 3)
    polys = np.asarray(polys, np.int64).reshape(-1, 4).copy()
    normals = np.asarray(normals, float).reshape(-1, 3)
    normals = normals / np.linalg.norm(normals, axis=1)[:, None]
    tags = np.broadcast_to(np.asarray(tags, np.int64), (len(polys),)).copy()
    for k, q in enumerate(polys):
        idx = q[q >= 0]
        if len(idx) < 3 or idx.max() >= len(verts):
            raise ValueError(f"polygon {k}: bad vertex indices {q}")
        if np.dot(_newell(verts[idx]), normals[k]) < 0.0:
            idx = idx[::-1]
            polys[k, :len(idx)] = idx
    return PolySurface(verts, polys, normals, tags)


def merge(*surfs):
    """Concatenate PolySurfaces (vertex indices re-offset)."""
    vs, ps, ns, ts, off = [], [], [], [], 0
    for s in surfs:
        p = s.polys.copy()
        p[p >= 0] += off
        vs.append(s.verts); ps.append(p); ns.append(s.normals); ts.append(s.tags)
        off += len(s.verts)
    return PolySurface(np.concatenate(vs), np.concatenate(ps), np.concatenate(ns), np.concatenate(ts))


def plate(cx, cy, z, lx, ly, nx=1, ny=1, tag=TAG_PLATE):
    """Horizontal plate centred (cx, cy) at height z, lx by ly (m), split nx by ny quads, normal +z."""
    xs = cx + np.linspace(-0.5 * lx, 0.5 * lx, nx + 1)
    ys = cy + np.linspace(-0.5 * ly, 0.5 * ly, ny + 1)
    verts = np.array([[x, y, z] for x in xs for y in ys])
    vid = lambda i, j: i * (ny + 1) + j  # noqa: E731
    polys = [[vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)] for i in range(nx) for j in range(ny)]
    return make_surface(verts, polys, np.tile([0.0, 0.0, 1.0], (len(polys), 1)), tag)


def profile_strips(x, z, width, y=0.0, n_y=1, tag=TAG_PLATE):
    """Ground from a profile z(x): the polyline (x_i, z_i) swept across y in y +- width/2, one
    quad per segment and across-strip (n_y strips), outward normal (-dz, 0, dx)/|.| (up for a
    rising x; a vertical riser of a step faces -x, a falling wall +x). x must not decrease
    (equal neighbours: a vertical wall); segments of zero length are refused.
    """
    x, z = np.asarray(x, float).reshape(-1), np.asarray(z, float).reshape(-1)
    if len(x) != len(z) or len(x) < 2:
        raise ValueError("profile: x and z need the same length >= 2")
    dx, dz = np.diff(x), np.diff(z)
    if np.any(dx < 0) or np.any(np.hypot(dx, dz) <= 0):
        raise ValueError("profile: x must not decrease and no segment may have zero length")
    ys = y + np.linspace(-0.5 * width, 0.5 * width, n_y + 1)
    verts = np.array([[xi, yj, zi] for xi, zi in zip(x, z) for yj in ys])
    vid = lambda i, j: i * (n_y + 1) + j  # noqa: E731
    polys, normals = [], []
    for i in range(len(x) - 1):
        n = np.array([-dz[i], 0.0, dx[i]]) / np.hypot(dx[i], dz[i])
        for j in range(n_y):
            polys.append([vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)])
            normals.append(n)
    return make_surface(verts, polys, normals, tag)


def patch_points(size_x, size_y, n_x, n_y, z=0.0):
    """A rectangular grid of n_x by n_y points on the plane z of a body frame, centred on its
    axis, each at the centre of its cell; tributary area size_x size_y / (n_x n_y).
    Returns pts (n_x n_y, 3), area (n_x n_y,)."""
    xs = -0.5 * size_x + (np.arange(n_x) + 0.5) * size_x / n_x
    ys = -0.5 * size_y + (np.arange(n_y) + 0.5) * size_y / n_y
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    pts = np.stack([X, Y, np.full_like(X, z)], axis=-1).reshape(-1, 3)
    return pts, np.full(len(pts), size_x * size_y / (n_x * n_y))


def cylinder_stop(x_c, z_c, radius, length_y, n_facets, tag=TAG_STOP):
    """Upper half of a horizontal cylinder (axis along y through (x_c, z_c), y in +-length_y/2).

    n_facets flat quads between theta_k = pi k / n_facets (theta from +x towards +z), vertices on
    the cylinder, facet normal (cos theta_mid, 0, sin theta_mid). A stop lying on a plate at z=0
    has z_c = radius.
    """
    th = np.pi * np.arange(n_facets + 1) / n_facets
    verts = []
    for t in th:
        for y in (-0.5 * length_y, 0.5 * length_y):
            verts.append([x_c + radius * np.cos(t), y, z_c + radius * np.sin(t)])
    polys = [[2 * k, 2 * k + 2, 2 * k + 3, 2 * k + 1] for k in range(n_facets)]
    tm = 0.5 * (th[:-1] + th[1:])
    normals = np.stack([np.cos(tm), np.zeros_like(tm), np.sin(tm)], axis=1)
    return make_surface(verts, polys, normals, tag)


def side_rail(y, x_len, height, facing, cx=0.0, tag=TAG_RAIL):
    """Vertical plate in the plane y, x in cx +- x_len/2, z in [0, height]; normal (0, sign(facing), 0).

    Use facing = -sign(y) so the normal points at the pan centre line.
    """
    hx = 0.5 * x_len
    verts = [[cx - hx, y, 0.0], [cx + hx, y, 0.0], [cx + hx, y, height], [cx - hx, y, height]]
    return make_surface(verts, [[0, 1, 2, 3]], [[0.0, float(np.sign(facing)), 0.0]], tag)


class PanGeometry(NamedTuple):
    """Dishpan dimensions (m), pan frame: plate top at z = 0, centre at the origin.
    The reference rig's values are in config/rig.yaml `pans` (scene.contact.data_sheet_pan)."""
    size_x: float          # plate length along x
    size_y: float          # plate width along y
    stop_radius: float     # cylindrical stops lying on the plate, axis along y
    stop_offset_x: float   # stop axes at x = +-stop_offset_x
    rail_height: float     # side guard rails, vertical plates
    rail_offset_y: float   # rails at y = +-rail_offset_y


def dishpan(kind, geom, plate_nx=4, plate_ny=2, stop_facets=8):
    """Dishpan in the pan frame (plate top at z=0, centre at the origin); geom: PanGeometry.

    'flat': the plate size_x by size_y. 'stops': plus two cylinder stops of stop_radius lying
    on the plate at x = +-stop_offset_x (spanning between the rails, y in +-rail_offset_y) and
    rails rail_height tall at y = +-rail_offset_y along the whole plate.
    """
    g = geom
    p = plate(0.0, 0.0, 0.0, g.size_x, g.size_y, plate_nx, plate_ny)
    if kind == "flat":
        return p
    if kind != "stops":
        raise ValueError(f"dishpan kind {kind!r}: expected 'stops' or 'flat'")
    r, span = g.stop_radius, 2.0 * g.rail_offset_y
    return merge(p,
                 cylinder_stop(g.stop_offset_x, r, r, span, stop_facets),
                 cylinder_stop(-g.stop_offset_x, r, r, span, stop_facets),
                 side_rail(g.rail_offset_y, g.size_x, g.rail_height, -1.0),
                 side_rail(-g.rail_offset_y, g.size_x, g.rail_height, +1.0))
