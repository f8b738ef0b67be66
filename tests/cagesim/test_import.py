"""cagesim.importers: SVG, DXF and image masks → simple polygons (round trips, curves, holes, choices, errors)."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest
import shapely

from analytic import Polygon
from analytic.tolerance import RES, TOL
from cagesim import load_polygon
from cagesim.errors import UsageError
from cagesim.importers import (
    DegenerateOutlineError,
    DisjointPartsError,
    HolesError,
    MissingExtraError,
    NonSimpleOutlineError,
    NoShapeError,
    OpenOutlineError,
    OutlineError,
    ShapeChoiceError,
    UnreadableOutlineError,
    UnsupportedFormatError,
    import_part,
    list_shapes,
    polygon_file_text,
    write_polygon_file,
)
from cagesim.importers.outline import bezier_points, chord_error, douglas_peucker
from tests.common import L_SHAPE, random_star, regular
from tests.fixtures.make_fixtures import rasterize, svg_polygon_path, write_dxf, write_png, write_svg

STAR = random_star(np.random.default_rng(3), 14, depth=0.4) * 10.0


def _same_polygon(P: Polygon, points: np.ndarray, tol: float) -> bool:
    """Same vertex count and boundaries within ``tol`` (any start vertex, any orientation)."""
    Q = Polygon.from_points(points)
    h = shapely.hausdorff_distance(shapely.LinearRing(P.vertices), shapely.LinearRing(Q.vertices))
    return P.n == Q.n and h <= tol


def hausdorff(a, b, step: float) -> float:
    """Hausdorff distance of two shapely lines: the larger of the two one-sided distances, taken from
    points every ``step`` along each line (plus its vertices) to the other line (exact point-to-line
    distances; an underestimate by at most ``step / 2``)."""
    out = 0.0
    for x, y in ((a, b), (b, a)):
        pts = shapely.get_coordinates(shapely.segmentize(x, step))
        out = max(out, float(shapely.distance(shapely.points(pts), y).max()))
    return out


def _true_hausdorff(P: Polygon, curve: np.ndarray) -> float:
    """Hausdorff distance between the polygon boundary and a densely sampled closed curve."""
    return hausdorff(shapely.LinearRing(P.vertices), shapely.LinearRing(curve), P.diameter / 500)


def _reported_error_is_checked(part) -> None:
    """The reported error agrees with the Hausdorff distance (shapely's, densified) and is within the tolerance."""
    a, b = shapely.LinearRing(part.polygon.vertices), shapely.LinearRing(part.flattened)
    ref = hausdorff(a, b, part.diameter / 200)  # vertices are sampled too: the farthest is one
    assert shapely.hausdorff_distance(a, b) <= ref + 1e-12 * part.diameter
    assert ref <= part.hausdorff * (1 + 1e-9) + 1e-12 * part.diameter
    assert part.hausdorff <= ref * 1.05 + 1e-12 * part.diameter
    assert part.hausdorff <= part.tolerance * part.diameter * (1 + 1e-12)


# ------------------------------------------------------------------ round trips of a known polygon
@pytest.mark.parametrize("points", [L_SHAPE * 7.0, STAR, regular(9, 3.0)], ids=["L", "star", "ninegon"])
def test_svg_round_trip(tmp_path, points):
    _reported_error_is_checked(import_part(write_svg(tmp_path / "d.svg", [svg_polygon_path(points)])))
    f = write_svg(tmp_path / "p.svg", [svg_polygon_path(points, id="part")])
    part = import_part(f, tolerance=1e-7)  # keep every vertex (some of the star's are nearly collinear)
    assert _same_polygon(part.polygon, points, 1e-9 * part.diameter)
    assert part.format == "svg" and part.shape.id == "part" and part.shapes == 1 and part.flatten == 0.0
    assert part.hausdorff == 0.0 and len(part.sha256) == 64


@pytest.mark.parametrize("points", [L_SHAPE * 7.0, STAR], ids=["L", "star"])
@pytest.mark.parametrize("kind", ["lwpolyline", "polyline"])
def test_dxf_round_trip(tmp_path, points, kind):
    f = write_dxf(tmp_path / "p.dxf", [{"type": kind, "points": points}])
    part = import_part(f, tolerance=1e-7)
    assert _same_polygon(part.polygon, points, 1e-9 * part.diameter)
    assert part.shape.kind == kind.upper() and part.shape.closed


@pytest.mark.parametrize("points", [L_SHAPE * 60.0, STAR * 9.0], ids=["L", "star"])
def test_png_round_trip_within_a_pixel(tmp_path, points):
    pts = points - points.min(axis=0) + 5.0
    size = (int(pts[:, 1].max()) + 6, int(pts[:, 0].max()) + 6)
    f = write_png(tmp_path / "m.png", rasterize(pts, size))
    part = import_part(f)
    # pixel centres in the polygon: the traced boundary is within a pixel of it; then the simplification
    h = hausdorff(shapely.LinearRing(part.polygon.vertices), shapely.LinearRing(pts), 0.05)
    assert h <= 1.0 + part.hausdorff + 1e-9
    assert part.pixel == pytest.approx(1.0 / part.diameter)
    assert part.tolerance == pytest.approx(max(TOL.outline, RES.mask_pixels * part.pixel))
    assert part.polygon.n < 40
    _reported_error_is_checked(part)


@pytest.mark.parametrize("variant", ["invert", "alpha"])
def test_png_black_on_white_and_alpha_masks(tmp_path, variant):
    pts = regular(7, 40.0) + 50.0
    mask = rasterize(pts, (100, 100))
    plain = import_part(write_png(tmp_path / "a.png", mask))
    other = import_part(write_png(tmp_path / "b.png", mask, **{variant: True}))
    assert np.array_equal(plain.polygon.vertices, other.polygon.vertices)


def test_polygon_file_reads_back_bit_for_bit(tmp_path):
    f = write_svg(tmp_path / "p.svg", [svg_polygon_path(STAR, id="s")])
    part = import_part(f)
    out = write_polygon_file(part, tmp_path / "s.toml")
    P = load_polygon(out)
    assert np.array_equal(P.vertices, part.polygon.vertices)
    text = out.read_text()
    assert text == polygon_file_text(part)
    for words in (f"sha256: {part.sha256}", "tolerance: 0.001 D", "hausdorff error:", f"source: {f}"):
        assert words in text
    assert not list(tmp_path.glob(".s.toml.*"))  # the temporary file was renamed


# ------------------------------------------------------------------ curves
@pytest.mark.parametrize("tolerance", [1e-2, 1e-3, 1e-4])
def test_svg_circle_within_tolerance(tmp_path, tolerance):
    R = 12.5
    f = write_svg(tmp_path / "c.svg", ['<circle id="c" cx="3" cy="4" r="12.5"/>'])
    part = import_part(f, tolerance=tolerance)
    centre = np.array([3.0, -4.0])
    r = np.hypot(*(part.polygon.vertices - centre).T)
    assert np.allclose(r, R, rtol=1e-12)  # vertices lie on the circle
    t = np.linspace(0, 2 * np.pi, 4001)[:-1]
    circle = centre + R * np.c_[np.cos(t), np.sin(t)]
    bound = (1 + RES.flatten_share) * tolerance * part.diameter
    assert _true_hausdorff(part.polygon, circle) <= bound * 1.001
    assert part.flatten <= RES.flatten_share * tolerance * 1.000001
    _reported_error_is_checked(part)
    # the flattening is not wasteful: at most ~2x the chords an optimal regular polygon needs at that error
    need = math.pi / math.acos(1 - RES.flatten_share * tolerance * 2)
    assert part.flattened_vertices <= 2.5 * need


def test_svg_curves_and_arcs_with_transforms(tmp_path):
    d = "M 0 0 L 30 0 Q 45 10 30 20 C 20 30 10 30 0 20 A 10 10 0 0 1 0 0 Z"
    f = write_svg(tmp_path / "k.svg", [f'<g transform="translate(5 5) rotate(20)"><path id="k" transform="scale(2 1.5)" d="{d}"/></g>'])
    part = import_part(f, tolerance=1e-3)
    import svgelements as se

    path = se.Path(d) * se.Matrix("scale(2 1.5)") * se.Matrix("translate(5 5) rotate(20)")
    path.reify()
    dense = np.concatenate([seg.npoint(np.linspace(0, 1, 801)) for seg in path if not isinstance(seg, (se.Move, se.Close))])
    dense = dense * np.array([1.0, -1.0])
    assert _true_hausdorff(part.polygon, dense) <= (1 + RES.flatten_share) * 1e-3 * part.diameter * 1.001
    _reported_error_is_checked(part)


def test_dxf_bulges_are_arcs(tmp_path):
    # a slot: two straight edges, two semicircles of radius 5 (bulge 1 = a half turn, counter-clockwise)
    f = write_dxf(tmp_path / "s.dxf", [{"type": "lwpolyline", "points": [(0, 0), (30, 0), (30, 10), (0, 10)], "bulges": [0, 1, 0, 1]}])
    part = import_part(f, tolerance=1e-3)
    slot = shapely.Point(0, 5).buffer(5, 1024).union(shapely.Point(30, 5).buffer(5, 1024)).union(shapely.box(0, 0, 30, 10))
    dense = np.asarray(slot.exterior.coords)[:-1]
    assert _true_hausdorff(part.polygon, dense) <= (1 + RES.flatten_share) * 1e-3 * part.diameter * 1.01
    assert part.polygon.diameter == pytest.approx(40.0, abs=1e-3 * 40.0)
    # a negative bulge is the mirror arc: the slot's caps bulge inward
    g = write_dxf(tmp_path / "n.dxf", [{"type": "lwpolyline", "points": [(0, 0), (30, 0), (30, 10), (0, 10)], "bulges": [0, -0.5, 0, -0.5]}])
    assert import_part(g).polygon.area < 300.0 < part.polygon.area


def test_dxf_circle_ellipse_and_spline(tmp_path):
    f = write_dxf(
        tmp_path / "c.dxf",
        [
            {"type": "circle", "center": (-40, 2), "radius": 10},
            {"type": "ellipse", "center": (50, 0), "major": (20, 10), "ratio": 0.4},
            {"type": "spline", "control": [(0, 0), (10, -5), (20, 0), (25, 10), (15, 20), (5, 15), (0, 0)], "closed": False},
            {"type": "spline", "control": regular(11, 8.0) * np.array([1.0, 0.6]) + np.array([0.0, 60.0]), "closed": True},
        ],
    )
    import ezdxf

    doc = ezdxf.readfile(f)
    ents = list(doc.modelspace())
    T = 1e-3
    for i, ent in enumerate(ents):
        part = import_part(f, index=i, tolerance=T)
        ct = ent.construction_tool() if ent.dxftype() == "SPLINE" else None
        if ent.dxftype() == "CIRCLE":
            t = np.linspace(0, 2 * np.pi, 4001)[:-1]
            dense = np.array([-40.0, 2.0]) + 10 * np.c_[np.cos(t), np.sin(t)]
        elif ent.dxftype() == "ELLIPSE":
            dense = np.array([tuple(v)[:2] for v in ent.construction_tool().vertices(np.linspace(0, 2 * np.pi, 4001)[:-1])])
        else:  # over the spline's domain (a periodic spline's knots run past it)
            knots = ct.knots()
            lo, hi = knots[ct.degree], knots[ct.count]
            dense = np.array([tuple(v)[:2] for v in ct.points(np.linspace(lo, hi, 4001))])[:-1]
        assert _true_hausdorff(part.polygon, dense) <= (1 + RES.flatten_share) * T * part.diameter * 1.001, ent.dxftype()
        _reported_error_is_checked(part)


def test_bezier_flattening_bound_holds():
    """At every parameter the curve is within eps of the chord at the same parameter (the proved bound)."""
    from math import comb

    rng = np.random.default_rng(0)
    for degree in (2, 3, 5):
        for _ in range(20):
            ctrl = rng.normal(size=(degree + 1, 2))
            eps = 10 ** rng.uniform(-4, -1)
            pts = bezier_points(ctrl, eps)
            n = len(pts) - 1
            t = np.linspace(0, 1, 50 * n + 1)
            curve = sum(comb(degree, k) * ((1 - t) ** (degree - k) * t**k)[:, None] * ctrl[k] for k in range(degree + 1))
            j = np.minimum((t * n).astype(int), n - 1)
            u = (t * n - j)[:, None]
            chord = (1 - u) * pts[j] + u * pts[j + 1]
            assert np.hypot(*(curve - chord).T).max() <= eps * (1 + 1e-9)
            assert n == 1 or np.hypot(*(curve - chord).T).max() > eps / 16  # and it is not wildly fine


def test_douglas_peucker_error_is_within_tolerance_and_measured_right():
    rng = np.random.default_rng(1)
    ring = random_star(rng, 300, depth=0.3)
    for tol in (1e-3, 1e-2, 5e-2, 0.2):
        keep = douglas_peucker(ring, tol)
        verts = ring[keep]
        h = chord_error(ring, verts)
        ref = hausdorff(shapely.LinearRing(verts), shapely.LinearRing(ring), 1e-3)
        assert h is not None and ref <= h * (1 + 1e-9) and h <= tol
        assert ref >= 0.9 * h  # the chord bound is (nearly) the Hausdorff distance itself
        assert len(keep) < len(ring)
    assert chord_error(ring, ring[::-1][:10]) is None
    assert chord_error(ring, ring[:3] + 0.5) is None


# ------------------------------------------------------------------ scale invariance
@pytest.mark.parametrize("factor", [1e-3, 25.4, 1e4])
def test_scale_invariance(tmp_path, factor):
    d = "M 0 0 L 30 0 Q 45 10 30 20 C 20 30 10 30 0 20 A 10 10 0 0 1 0 0 Z"
    a = import_part(write_svg(tmp_path / "a.svg", [f'<path d="{d}"/>']))
    b = import_part(write_svg(tmp_path / "b.svg", [f'<path transform="scale({factor})" d="{d}"/>']))
    assert a.polygon.n == b.polygon.n
    assert np.allclose(b.polygon.vertices / factor, a.polygon.vertices, atol=1e-9 * a.diameter)
    assert b.hausdorff_relative == pytest.approx(a.hausdorff_relative, rel=1e-6)


def test_svg_in_millimetres_keeps_user_units(tmp_path):
    # 100 mm wide, drawn in mm: coordinates are the viewBox units, not CSS pixels
    sq = np.array([[10, 10], [60, 10], [60, 40], [10, 40]], float)
    f = write_svg(tmp_path / "mm.svg", [svg_polygon_path(sq)], width="100mm", height="50mm", viewbox="0 -50 100 50")
    part = import_part(f)
    assert _same_polygon(part.polygon, sq, 1e-9)
    g = write_svg(tmp_path / "px.svg", [svg_polygon_path(sq)], width="100mm", height="50mm")
    assert _same_polygon(import_part(g).polygon, sq, 1e-9)  # no viewBox: user units are the drawing's own
    scaled = import_part(f, scale=0.001)  # metres
    assert np.allclose(scaled.polygon.vertices, part.polygon.vertices * 0.001)


def test_dxf_in_millimetres_and_mirrored_ocs(tmp_path):
    pts = L_SHAPE * 25.4
    a = import_part(write_dxf(tmp_path / "a.dxf", [{"type": "lwpolyline", "points": pts}]))
    assert _same_polygon(a.polygon, pts, 1e-9 * a.diameter)
    import ezdxf

    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline([(x, y) for x, y in pts], close=True, dxfattribs={"extrusion": (0, 0, -1)})
    doc.saveas(tmp_path / "m.dxf")
    mirrored = import_part(tmp_path / "m.dxf")
    assert _same_polygon(mirrored.polygon, pts * np.array([-1.0, 1.0]), 1e-9 * a.diameter)


# ------------------------------------------------------------------ holes, several shapes, several parts
def test_svg_hole_refused_unless_outer(tmp_path):
    outer = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    hole = np.array([[3, 3], [6, 3], [6, 6], [3, 6]], float)
    f = write_svg(tmp_path / "h.svg", [svg_polygon_path(outer, holes=[hole], id="ring")])
    with pytest.raises(HolesError) as e:
        import_part(f)
    assert e.value.holes == 1 and e.value.areas == (9.0,) and "--outer" in str(e.value)
    part = import_part(f, outer=True)
    assert part.holes_dropped == 1 and _same_polygon(part.polygon, outer, 1e-9)


def test_dxf_contour_inside_another_is_a_hole(tmp_path):
    plate = {"type": "lwpolyline", "points": [(0, 0), (50, 0), (50, 30), (0, 30)]}
    f = write_dxf(tmp_path / "p.dxf", [plate, {"type": "circle", "center": (10, 10), "radius": 3}, {"type": "circle", "center": (80, 10), "radius": 3}])
    with pytest.raises(HolesError) as e:
        import_part(f, index=0)
    assert e.value.holes == 1 and e.value.areas[0] == pytest.approx(math.pi * 9, rel=1e-2)
    assert import_part(f, index=0, outer=True).holes_dropped == 1
    assert import_part(f, index=1).polygon.n > 8  # the hole itself is a part too


def test_png_hole_refused_unless_outer(tmp_path):
    mask = rasterize(np.array([[5, 5], [60, 5], [60, 60], [5, 60]], float), (70, 70), holes=[np.array([[20, 20], [40, 20], [40, 40], [20, 40]], float)])
    f = write_png(tmp_path / "r.png", mask)
    shapes, _ = list_shapes(f)
    assert len(shapes) == 1 and shapes[0].rings == 2
    with pytest.raises(HolesError):
        import_part(f)
    part = import_part(f, outer=True)
    assert part.holes_dropped == 1 and part.polygon.area == pytest.approx(54 * 54, rel=0.03)  # pixels 6..59, simplified to 1 px


def test_several_shapes_listed_and_chosen(tmp_path):
    f = write_svg(
        tmp_path / "m.svg",
        [svg_polygon_path(L_SHAPE, id="ell"), '<rect x="10" y="0" width="4" height="2"/>', '<circle id="disc" cx="30" cy="0" r="2"/>', "<text>label</text>"],
    )
    shapes, skipped = list_shapes(f)
    assert [s.id for s in shapes] == ["ell", "rect#1", "disc"] and [s.kind for s in shapes] == ["path", "rect", "circle"]
    assert skipped == {"text": 1}
    assert import_part(f, index=1).polygon.area == pytest.approx(8.0)
    assert import_part(f, shape_id="disc").polygon.area == pytest.approx(math.pi * 4, rel=5e-3)
    with pytest.raises(ShapeChoiceError) as e:
        import_part(f)
    assert e.value.count == 3 and e.value.choice is None and "--index" in str(e.value)
    with pytest.raises(ShapeChoiceError, match="index 3"):
        import_part(f, index=3)
    with pytest.raises(ShapeChoiceError, match="'nope'"):
        import_part(f, shape_id="nope")
    with pytest.raises(UsageError):
        import_part(f, index=0, shape_id="ell")


def test_png_components_largest_first(tmp_path):
    mask = rasterize(regular(6, 20.0) + 30, (60, 120)) | rasterize(regular(5, 10.0) + np.array([90.0, 30.0]), (60, 120))
    f = write_png(tmp_path / "two.png", mask)
    shapes, _ = list_shapes(f)
    assert [s.id for s in shapes] == ["c0", "c1"]
    assert import_part(f, index=0).polygon.area > import_part(f, shape_id="c1").polygon.area


def test_disjoint_subpaths_refused(tmp_path):
    a = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    f = write_svg(tmp_path / "d.svg", [svg_polygon_path(a, holes=[a + 5.0])])
    with pytest.raises(DisjointPartsError) as e:
        import_part(f)
    assert e.value.parts == 2 and e.value.areas == (1.0, 1.0)


# ------------------------------------------------------------------ degenerate and bad input
def test_self_crossing_outline_refused(tmp_path):
    bowtie = np.array([[0, 0], [4, 4], [4, 0], [0, 4]], float)
    f = write_svg(tmp_path / "b.svg", [svg_polygon_path(bowtie)])
    with pytest.raises(NonSimpleOutlineError) as e:
        import_part(f)
    assert e.value.stage == "flattened" and e.value.where == pytest.approx((2.0, 2.0))
    g = write_dxf(tmp_path / "b.dxf", [{"type": "lwpolyline", "points": bowtie}])
    with pytest.raises(NonSimpleOutlineError):
        import_part(g)


def test_degenerate_outlines_refused(tmp_path):
    line = np.array([[0, 0], [1, 1], [2, 2], [3, 3]], float)
    with pytest.raises(DegenerateOutlineError) as e:
        import_part(write_svg(tmp_path / "l.svg", [svg_polygon_path(line)]))
    assert e.value.area == 0.0 and e.value.vertices == 4
    with pytest.raises(NoShapeError):  # SVG does not render a rectangle of height 0: svgelements drops it
        import_part(write_svg(tmp_path / "z.svg", ['<rect x="0" y="0" width="5" height="0.0"/>']))
    with pytest.raises(DegenerateOutlineError):
        import_part(write_svg(tmp_path / "p.svg", ['<polygon points="0,0 5,0 5,0 0,0"/>']))
    with pytest.raises(DegenerateOutlineError):
        import_part(write_dxf(tmp_path / "c.dxf", [{"type": "lwpolyline", "points": [(1, 1), (1, 1), (1, 1)]}]))


def test_open_curves_refused(tmp_path):
    f = write_svg(tmp_path / "o.svg", ['<polyline id="u" points="0,0 10,0 10,10 0,10"/>'])
    with pytest.raises(OpenOutlineError) as e:
        import_part(f)
    assert e.value.gap == pytest.approx(10.0)
    # ends that meet within the tolerance close the shape, as a renderer fills it
    g = write_svg(tmp_path / "c.svg", ['<path d="M 0 0 L 10 0 L 10 10 L 0.001 0.001"/>'])
    assert import_part(g).polygon.n == 3
    h = write_dxf(tmp_path / "a.dxf", [{"type": "arc", "center": (0, 0), "radius": 5, "start": 0, "end": 90}, {"type": "lwpolyline", "points": L_SHAPE, "closed": False}])
    shapes, _ = list_shapes(h)
    assert [s.closed for s in shapes] == [False, False]
    with pytest.raises(OpenOutlineError):
        import_part(h, index=0)
    with pytest.raises(OpenOutlineError):
        import_part(h, index=1)


def test_files_without_shapes_and_unreadable_files(tmp_path):
    with pytest.raises(NoShapeError) as e:
        import_part(write_svg(tmp_path / "t.svg", ["<text>only words</text>"]))
    assert e.value.skipped == {"text": 1}
    with pytest.raises(NoShapeError, match="1 LINE"):
        import_part(write_dxf(tmp_path / "l.dxf", [{"type": "line", "start": (0, 0), "end": (1, 1)}]))
    empty = tmp_path / "e.png"
    write_png(empty, np.zeros((8, 8), bool))
    with pytest.raises(NoShapeError, match="empty"):
        import_part(empty)
    bad = tmp_path / "bad.svg"
    bad.write_text("<svg><path d=")
    with pytest.raises(UnreadableOutlineError):
        import_part(bad)
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not a png")
    with pytest.raises(UnreadableOutlineError):
        import_part(junk)
    with pytest.raises(UnsupportedFormatError) as u:
        import_part(tmp_path / "x.stl")
    assert ".svg" in u.value.supported
    for bad_tol in (0.0, -1e-3, 0.5, float("nan")):
        with pytest.raises(UsageError):
            import_part(write_svg(tmp_path / "ok.svg", [svg_polygon_path(L_SHAPE)]), tolerance=bad_tol)
    with pytest.raises(UsageError):
        import_part(tmp_path / "ok.svg", scale=0.0)


@pytest.mark.parametrize("module,suffix,package", [("svgelements", ".svg", "svgelements"), ("ezdxf", ".dxf", "ezdxf"), ("contourpy", ".png", "contourpy")])
def test_missing_extra_names_it(tmp_path, monkeypatch, module, suffix, package):
    f = tmp_path / f"p{suffix}"
    if suffix == ".svg":
        write_svg(f, [svg_polygon_path(L_SHAPE)])
    elif suffix == ".dxf":
        write_dxf(f, [{"type": "lwpolyline", "points": L_SHAPE}])
    else:
        write_png(f, rasterize(L_SHAPE * 5 + 2, (16, 16)))
    monkeypatch.setitem(sys.modules, module, None)  # `import module` now raises ImportError
    with pytest.raises(MissingExtraError) as e:
        import_part(f)
    assert e.value.package == package and e.value.extra == "import" and "pip install 'cagesim[import]'" in str(e.value)
    assert isinstance(e.value, OutlineError) and isinstance(e.value, UsageError)


def test_analytic_imports_none_of_the_import_libraries():
    import subprocess

    code = "import sys, analytic; bad = [m for m in ('svgelements', 'ezdxf', 'contourpy', 'PIL') if m in sys.modules]; print(bad)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "[]"
