"""Hostile drawings: a located one-line error, or bounded work, in seconds and bounded memory (issue 23).

Each test is one finding of the adversarial battery (or one found beside it), built by a small
generator: what used to hang, run out of memory, crash or silently import a wrong model, and what
it does now. Imports run in a forked child under a 2 GiB address-space limit (`MEMORY`); the
`TIMEOUT` is the failure detector for a hang, not a timing assertion. A refused drawing gives
exactly one problem, naming the file, the element and the limit; the command line checks
(subprocesses, the same limits) add the exit status, the one line and that nothing is written.
"""
import json
import multiprocessing
import os
import resource
import subprocess
import sys
import traceback

import numpy as np
import pytest

from toon25d.authoring import DrawingError, import_drawing
from toon25d.authoring import read_svg as rs

TOON25D = [sys.executable, "-m", "toon25d"]
TIMEOUT = 20  # seconds: every case here answers in about one, on a loaded 2-core machine
MEMORY = 2 << 30  # bytes of address space for each child

HEAD = ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
        'xmlns:xlink="http://www.w3.org/1999/xlink" width="400" height="400" viewBox="0 0 400 400"{root}>')
BODY = '<path id="body" style="fill:#3366cc" d="M 150,100 L 250,100 L 250,300 L 150,300 Z"/>'


def svg(body, root=""):
    return (HEAD.format(root=root) + body + "</svg>").encode()


def layer(label, body):
    return f'<g inkscape:groupmode="layer" id="L{label}" inkscape:label="{label}">{body}</g>'


def limit_memory():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


def in_child(fn):
    """``fn()`` in a forked child under `MEMORY`; the test fails after `TIMEOUT`, or on any exception."""
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)

    def child():
        limit_memory()
        try:
            send.send(("ok", fn()))
        except BaseException:  # noqa: BLE001  the finding: anything escaping is a crash
            send.send(("crash", traceback.format_exc()[-3000:]))

    process = context.Process(target=child, daemon=True)
    process.start()
    try:
        if not receive.poll(TIMEOUT):
            pytest.fail(f"no answer in {TIMEOUT} s (a hang, or work out of bounds)")
        try:
            status, answer = receive.recv()
        except EOFError:
            pytest.fail("the child died without an answer (out of memory?)")
    finally:
        process.kill()
        process.join()
    if status == "crash":
        pytest.fail(f"crashed:\n{answer}")
    return answer


def import_in_child(source, options=None):
    """`import_drawing(source)` in a child: ("ok", document, warnings) or ("refused", problems, [])."""
    def run():
        try:
            result = import_drawing(source, options)
            return "ok", result.document, result.warnings
        except DrawingError as e:
            return "refused", [str(p) for p in e.problems], []

    return in_child(run)


def refused(tmp_path, data, *fragments, name="hostile.svg", options=None):
    """The one problem importing `data` from a file gives; it names the file and holds every fragment."""
    path = tmp_path / name
    path.write_bytes(data)
    answer = import_in_child(str(path), options)
    assert answer[0] == "refused", f"imported: {answer[2]}"
    problems = answer[1]
    assert len(problems) == 1, problems
    assert problems[0].startswith(f"{path}:"), problems
    for fragment in fragments:
        assert fragment in problems[0], problems
    return problems[0]


def imported(data):
    answer = import_in_child(data)
    assert answer[0] == "ok", answer[1]
    return answer[1], answer[2]


def cli(*args, timeout=TIMEOUT + 40):
    return subprocess.run(TOON25D + [str(a) for a in args], capture_output=True, text=True, timeout=timeout,
                          preexec_fn=limit_memory)


def assert_cli_refused(res, prefix, fragment, output):
    out = res.stdout + res.stderr
    assert res.returncode == 1, out
    assert "Traceback" not in out, out
    lines = [line for line in out.splitlines() if line.startswith(prefix)]
    assert len(lines) == 1 and fragment in lines[0], out
    assert not os.path.exists(output)


# -- clones (<use>) ----------------------------------------------------------------------

def use_bomb(width, depth):
    """`depth` levels of groups, each holding `width` clones of the level below: width**depth rects."""
    defs = '<rect id="u0" x="0" y="0" width="1" height="1" fill="red"/>'
    for k in range(1, depth + 1):
        defs += f'<g id="u{k}">' + f'<use xlink:href="#u{k - 1}"/>' * width + "</g>"
    return defs, f'<use id="bomb" xlink:href="#u{depth}"/>'


def test_nested_clones_in_defs_are_never_expanded():
    """Was: no answer in 60 s (svgelements expanded 2**30 clones)."""
    defs, bomb = use_bomb(2, 30)
    document, warnings = imported(svg(f"<defs>{defs}</defs>" + layer("front", BODY + bomb)))
    assert document == imported(svg(layer("front", BODY)))[0]
    assert any("<use id='bomb'>" in w and "a clone of '#u30'" in w for w in warnings), warnings


def test_nested_clones_in_a_hidden_group_are_never_expanded():
    """Was: no answer in 60 s (10**9 clones: hidden groups are made visible for svgelements)."""
    defs, bomb = use_bomb(10, 9)
    document, _ = imported(svg(layer("front", BODY + f'<g id="hid" style="display:none"><defs>{defs}</defs>{bomb}</g>')))
    assert document == imported(svg(layer("front", BODY)))[0]


CLONE = '<use id="clone" xlink:href="#body" transform="translate(130,0)"/>'
ORIGIN = ' data-toon25d-origin="200 200"'


@pytest.mark.parametrize("where", ["same layer", "other layer"])
def test_a_clone_never_moves_the_shape_it_clones(where):
    """Was: silent wrong model: the clone's geometry replaced the original's (the body at x 80..180, not -50..50)."""
    side = layer("right", '<path id="body-r" inkscape:label="body" style="fill:#3366cc" '
                          'd="M 170,100 L 230,100 L 230,300 L 170,300 Z"/>')
    plain = svg(layer("front", BODY) + side, ORIGIN)
    cloned = (svg(layer("front", BODY + CLONE) + side, ORIGIN) if where == "same layer"
              else svg(layer("front", BODY) + side[:-4] + CLONE + "</g>", ORIGIN))
    document, warnings = imported(cloned)
    assert document == imported(plain)[0]
    xs = np.array(document["parts"][0]["mesh"]["vertices"])[:, 0]
    assert xs.min() == -50 and xs.max() == 50
    assert any("<use id='clone'>" in w and "Unlink Clone" in w for w in warnings), warnings


def test_clones_without_a_namespace_are_never_expanded_either():
    """svgelements expands a <use> of no namespace as it does one of SVG's."""
    defs, bomb = use_bomb(2, 30)
    defs, bomb = (x.replace("<use ", '<use xmlns="" ') for x in (defs, bomb))
    document, _ = imported(svg(f"<defs>{defs}</defs>" + layer("front", BODY + bomb)))
    assert document == imported(svg(layer("front", BODY)))[0]


def test_solve_of_a_drawing_with_a_clone_puts_the_original_where_it_is_drawn(tmp_path):
    """The battery's command: `solve DRAWING --view 0,0,0` put the body at x 80..180."""
    path = tmp_path / "cloned.svg"
    path.write_bytes(svg(layer("front", BODY + CLONE), ORIGIN))
    res = cli("solve", path, "--view", "0,0,0", "--json")
    assert res.returncode == 0, res.stdout + res.stderr
    xs = np.array(json.loads(res.stdout)["parts"][0]["vertices"])[:, 0]
    assert abs(xs.min() + 50) < 1e-6 and abs(xs.max() - 50) < 1e-6


# -- references, paths and curves ------------------------------------------------------------

def test_a_30000_link_gradient_chain_is_located(tmp_path):
    """Was: no answer in 60 s (a search of the whole tree for every link)."""
    n = 30_000
    grads = '<linearGradient id="g0"><stop offset="0" stop-color="#ff0000"/></linearGradient>'
    grads += "".join(f'<linearGradient id="g{k}" xlink:href="#g{k - 1}"/>' for k in range(1, n))
    part = f'<path id="body" style="fill:url(#g{n - 1})" d="M 150,100 L 250,100 L 250,300 L 150,300 Z"/>'
    refused(tmp_path, svg(f"<defs>{grads}</defs>" + layer("front", part)),
            "view 'front' > part 'body': fill url(#g29999)", f"longer than {rs.MAX_GRADIENT_LINKS} links")


def test_a_path_of_a_million_commands_is_located(tmp_path):
    """Was: no answer in 60 s."""
    d = "M 0,0 " + "L 1,1 " * 1_000_000 + "Z"
    refused(tmp_path, svg(layer("front", f'<path id="body" style="fill:#000" d="{d}"/>')),
            "<path id='body'>", f"over {rs.MAX_SHAPE_NUMBERS:,} numbers in its path data")


def test_a_path_of_100000_curves_is_located(tmp_path):
    """Was: no answer in 60 s (at least 8 points a curve, flattened in Python)."""
    d = "M 0,0 " + " ".join(f"C 1,{k % 5} 2,3 {k % 50},4" for k in range(100_000)) + " Z"
    refused(tmp_path, svg(layer("front", f'<path id="body" style="fill:#000" d="{d}"/>')),
            "<path id='body'>", "numbers in its path data")


def spiral_band(turns, gap=0.4, step=1.0):
    """A thin closed band along a spiral of half-circle arcs: 2 * turns arcs, each about as long as the
    shape is wide, so flattening (300 points a shape size) asks for about 470 points an arc."""
    def spiral(r0):
        points, d = [(r0, 0.0)], []
        for k in range(turns):
            r = r0 + k * step
            sign = -1 if k % 2 == 0 else 1
            end = (sign * (r + step), 0.0)
            d.append(f"A {r + step / 2},{r + step / 2} 0 0 1 {end[0]},{end[1]}")
            points.append(end)
        return points, d

    outer, outer_d = spiral(1.0 + gap)
    inner, _ = spiral(1.0)
    back = []
    for k in range(turns, 0, -1):  # the inner spiral walked back: each arc reversed (sweep 0)
        r = 1.0 + (k - 1) * step
        back.append(f"A {r + step / 2},{r + step / 2} 0 0 0 {inner[k - 1][0]},{inner[k - 1][1]}")
    return (f"M {outer[0][0]},{outer[0][1]} " + " ".join(outer_d) + f" L {inner[-1][0]},{inner[-1][1]} "
            + " ".join(back) + " Z")


def test_curves_that_flatten_to_a_million_points_are_located(tmp_path):
    """Was: no answer in 60 s: 2,000 arcs (14,000 numbers) flatten to about 470,000 points."""
    d = spiral_band(1000)
    line = refused(tmp_path, svg(layer("front", f'<path id="body" style="fill:#000" d="{d}"/>')),
                   "view 'front' > part 'body': the outline's curves flatten to",
                   f"over the limit of {rs.MAX_PART_POINTS:,} for one part")
    count = int(line.split("flatten to ")[1].split(" points")[0].replace(",", ""))
    assert count > 400_000


def test_a_part_of_4000_subpaths_is_located(tmp_path):
    """Was: no answer in 60 s (every pair of subpaths tested for nesting); then `boundary_loops.LoopLimitError`
    escaping `import_drawing` (the nesting's limit, found after flattening, with no part named)."""
    d = " ".join(f"M {k % 60 * 6},{k // 60 * 6} l 4,0 l 0,4 z" for k in range(4000))
    refused(tmp_path, svg(layer("front", f'<path id="body" style="fill:#000" d="{d}"/>')),
            "view 'front' > part 'body'", f"4,000 subpaths (outlines and holes) in one part, over the limit of "
                                          f"{rs.MAX_PART_LOOPS:,}")


def test_an_arc_with_a_huge_radius_is_located(tmp_path):
    """Was: ValueError (cannot convert float NaN to integer) from `svg_outlines.outline_loops`."""
    d = "M 150,100 A 1e300 1e300 0 0 1 250,100 L 250,300 Z"
    refused(tmp_path, svg(layer("front", f'<path id="body" style="fill:#000" d="{d}"/>')),
            "view 'front' > part 'body'", "no finite points")


# -- counts: parts, elements, attributes, markup ------------------------------------------------

def rects(n, per_row=100):
    return "".join(f'<rect id="p{k}" x="{k % per_row * 4}" y="{k // per_row * 4}" width="3" height="3" fill="#000"/>'
                   for k in range(n))


def test_10000_parts_in_a_view_are_located(tmp_path):
    """Was: no answer in 60 s (every part meshed)."""
    refused(tmp_path, svg(layer("front", rects(10_000))), "layer <g id='Lfront'>",
            f"over {rs.MAX_PARTS:,} shapes in one view")


def test_100000_parts_are_located(tmp_path):
    """Was: no answer in 60 s."""
    refused(tmp_path, svg(layer("front", rects(100_000))), f"too many elements: over {rs.MAX_ELEMENTS:,}")


def test_2304_parts_over_9_views_are_located(tmp_path):
    """Was: no answer in 60 s (each part meshed, each drawing of it matched)."""
    views = "".join(layer(f"v{k} yaw={k * 15}", rects(256)) for k in range(9))
    refused(tmp_path, svg(views), "layer <g id='Lv8 yaw=120'>", f"over {rs.MAX_DRAWN_PARTS:,} shapes in the views")


def squares(n, side=100):
    return "".join(f'<rect id="s{k}" x="{k * (side + 10)}" y="0" width="{side}" height="{side}" fill="#000"/>'
                   for k in range(n))


def test_meshes_over_the_model_limit_are_located(tmp_path):
    """Each mesh under the mesher's own limit, but together over the model's: refused at the part that
    passes it, before it is meshed (the limit lowered here, so that the parts before it mesh quickly)."""
    from toon25d.authoring import ImportOptions
    from toon25d.authoring import import_state as dd
    from toon25d.cli.advice import advised

    path = tmp_path / "squares.svg"
    path.write_bytes(svg(layer("front", squares(6))))

    def run():
        dd.MAX_MODEL_VERTICES = 2_000  # in the child only
        try:
            import_drawing(str(path), ImportOptions(edge_length=5.0))  # about 450 vertices a square
        except DrawingError as e:
            return [str(p) for p in e.problems], [str(advised(p)) for p in e.problems]
        return [], []

    problems, advised_problems = in_child(run)
    assert len(problems) == 1 and problems[0].startswith(f"{path}:1: view 'front' > part 's4': the model's meshes "
                                                         "would have about 2,"), problems
    assert "over the limit of 2,000 (hint: a longer edge length, or fewer parts" in problems[0]  # the library's
    assert "over the limit of 2,000 (hint: a longer edge length with --edge" in advised_problems[0]  # the CLI's
    assert dd.MAX_MODEL_VERTICES == 32_768


def test_meshes_over_the_limit_in_all_views_are_located(tmp_path):
    from toon25d.authoring import ImportOptions
    from toon25d.authoring.import_state import MAX_VIEW_VERTICES

    views = layer("front", squares(1)) + "".join(layer(f"v{k} yaw={k}", "") for k in range(1, 100))
    refused(tmp_path, svg(views), "view 'front' > part 's0'", f"({MAX_VIEW_VERTICES:,} vertices in all its key views",
            options=ImportOptions(edge_length=2.0))


def test_20000_views_are_located(tmp_path):
    """Was: no answer in 60 s (every pair of views compared for the same rotation)."""
    views = layer("front", BODY) + "".join(layer(f"v{k} yaw={k * 0.01}", "") for k in range(1, 20_000))
    refused(tmp_path, svg(views), f"20,000 views, over the limit of {rs.MAX_VIEWS} in one pose")


def test_1100_views_in_all_poses_are_located(tmp_path):
    poses = "".join(f'<g inkscape:label="pose p{p} t={p}">' + layer("front", BODY)
                    + "".join(layer(f"v{k} yaw={k}", "") for k in range(1, 100)) + "</g>" for p in range(11))
    refused(tmp_path, svg(poses), "pose group 'pose p10 t=10'", f"over {rs.MAX_KEY_VIEWS:,} views in all poses")


def test_a_base_view_without_parts_is_located(tmp_path):
    """Was: ValueError (need at least one array to concatenate) from `drawing_to_document._origin`."""
    refused(tmp_path, svg(layer("front", "") + layer("right", "")), "view 'front': the base view draws no parts")


def test_an_element_with_100000_attributes_is_located(tmp_path):
    """Was: no answer in 60 s (lxml lists attributes in quadratic time), and then no end to SIGTERM."""
    attributes = " ".join(f'data-a{k}="1"' for k in range(100_000))
    refused(tmp_path, svg(layer("front", BODY.replace("<path ", f"<path {attributes} "))),
            "<path id='body'>: 100,003 attributes", f"limit of {rs.MAX_ATTRIBUTES}")


def test_inherited_attributes_cost_nothing():
    """Was: 27 s for 600 kB and 2,000 shapes (in svgelements every element copies all its groups' attributes)."""
    groups = "".join(f'<g id="g{d}" ' + " ".join(f'a{d}_{k}="1"' for k in range(200)) + ">" for d in range(200))
    document, _ = imported(svg(f'<g id="#junk">{groups}{rects(4000)}' + "</g>" * 201 + layer("front", BODY)))
    assert document == imported(svg(layer("front", BODY)))[0]


def test_a_million_tags_are_refused_before_parsing(tmp_path):
    """Was: over 60 s (a million elements through svgelements); 64 MB of them took 2.1 GB to parse."""
    refused(tmp_path, svg(layer("front", BODY) + '<g id="#junk">' + "<g/>" * 1_000_000 + "</g>"),
            "1,000,0", f"the limit is {rs.MAX_TAGS:,}")


def test_transforms_nested_past_the_limit_are_located(tmp_path):
    """Was: no answer in 20 s: svgelements joins all the groups' transforms into each element's and parses them
    there (100 groups of 10 matrices over 4,000 shapes)."""
    matrices = "matrix(1,0,0,1,0,0) " * 10
    junk = '<g id="#junk">' + f'<g transform="{matrices}">' * 100 + rects(4000) + "</g>" * 101
    refused(tmp_path, svg(layer("front", BODY) + junk), "<g>", f"over {rs.MAX_TRANSFORM_NUMBERS} numbers together")


# -- stylesheets -------------------------------------------------------------------------

def test_a_long_universal_style_rule_costs_nothing():
    """Was: 85 s for 160 kB (svgelements joined the rule's text into every element's style and parsed it)."""
    sheet = "<style>*{" + "fill:#ff0000;" * 10_000 + "}</style>"
    document, _ = imported(svg(sheet + layer("front", BODY) + '<g id="#junk">' + "<g/>" * 8000 + "</g>"))
    assert document == imported(svg(layer("front", BODY)))[0]


def test_a_stylesheet_without_braces_costs_nothing():
    """Was: 26 to 36 s for 32 kB, so about 2 minutes for these 64 kB (svgelements' rule pattern is quadratic
    on text without braces)."""
    document, _ = imported(svg("<style>" + "a" * 65536 + "</style>" + layer("front", BODY)))
    assert document == imported(svg(layer("front", BODY)))[0]


def test_a_stylesheet_past_the_limit_is_located(tmp_path):
    refused(tmp_path, svg("<style>.a{fill:red}" + " " * rs.MAX_STYLESHEET + "</style>" + layer("front", BODY)),
            "<style>", f"over {rs.MAX_STYLESHEET:,} characters")


def test_stylesheets_give_the_properties_svgelements_gave():
    """The sheets, applied once, give what svgelements' own handling gave (checked against it before the
    change, and on thousands of random sheets): rules of the sheets before an element, in the order *, tag,
    #id, then per class .class and tag.class, then the inline style; and svgelements' running of the *
    rules' last declaration into the tag rules' first (here both path fills are lost, so 'd' keeps its
    layer's fill)."""
    sheet = ("<style>.red{fill:#ff0000}.half{fill-opacity:0.5} rect.blue{fill:#0000ff} #c{fill:#00ff00}"
             "*{stroke:none;fill:#010203} path{fill:#040506}</style>")
    parts = ('<path id="a" class="red half" d="M 0,0 L 10,0 L 10,10 Z"/>'
             '<rect id="b" class="blue" x="20" y="0" width="5" height="5"/>'
             '<rect id="c" class="red" x="30" y="0" width="5" height="5" style="fill-opacity:0.25"/>'
             '<path id="d" d="M 40,0 L 50,0 L 50,10 Z"/>'
             '<path id="e" style="fill:#0a0b0c" d="M 60,0 L 70,0 L 70,10 Z"/>')
    drawing = rs.read_svg(svg(sheet + layer("front", parts).replace("<g ", '<g style="fill:#070809" ', 1)))
    colors = {p.name: [round(c * 255, 2) for c in p.color] for p in drawing.poses[0].views[0].parts}
    assert colors == {"a": [255, 0, 0, 127.5], "b": [0, 0, 255, 255], "c": [255, 0, 0, 63.75],
                      "d": [7, 8, 9, 255], "e": [10, 11, 12, 255]}


# -- attributes the importer reads --------------------------------------------------------------

def test_parts_order_nested_past_the_json_decoder_is_a_warning():
    """Was: RecursionError from the JSON decoder. The attribute is an optional hint: the base view's order is used."""
    nested = "[" * 100_000 + "]" * 100_000
    document, warnings = imported(svg(layer("front", BODY), f" data-toon25d-parts='{nested}'"))
    assert document == imported(svg(layer("front", BODY)))[0]
    assert "data-toon25d-parts is not a JSON list of names: the base view's order is used" in warnings


def test_a_mesh_index_too_large_for_int64_is_a_warning():
    """Was: OverflowError from `drawing_to_document._kept_mesh`. A kept mesh that does not parse is meshed anew."""
    part = BODY.replace("<path ", '<path data-toon25d-mesh="150,100 250,100 250,300;0,1,' + "9" * 30 + '" ')
    document, warnings = imported(svg(layer("front", part)))
    assert document == imported(svg(layer("front", BODY)))[0]
    assert "view 'front' > part 'body': data-toon25d-mesh does not parse; the part is meshed anew" in warnings


def kept_mesh_part(vertices, triangles):
    mesh = " ".join(f"{x},{y}" for x, y in vertices) + ";" + " ".join(",".join(map(str, t)) for t in triangles)
    return BODY.replace("<path ", f'<path data-toon25d-mesh="{mesh}" ')


def test_a_kept_mesh_over_the_mesher_limit_is_meshed_anew():
    """A data-toon25d-mesh of a million vertices (64 MB) would be factored for ARAP as it is: over the
    mesher's limit it is a warning, and the part is meshed from its outline, as any other."""
    from toon25d.authoring.polygon_mesh import MAX_MESH_VERTICES

    n = MAX_MESH_VERTICES + 1
    strip = [(150 + 100 * k / (n // 2), 100 + 200 * (k % 2)) for k in range(n)]
    # Counter-clockwise once y is up: the strip's triangles alternate.
    part = kept_mesh_part(strip, [(k, k + 1, k + 2) if k % 2 == 0 else (k + 1, k, k + 2) for k in range(n - 2)])
    document, warnings = imported(svg(layer("front", part)))
    assert document == imported(svg(layer("front", BODY)))[0]
    assert any(f"data-toon25d-mesh has over {MAX_MESH_VERTICES:,} vertices" in w for w in warnings), warnings


def test_a_kept_mesh_with_more_loops_than_the_nesting_takes_is_meshed_anew():
    """Was: `boundary_loops.LoopLimitError` escaping `import_drawing` (1,001 separate triangles kept)."""
    from toon25d.authoring.boundary_loops import MAX_LOOPS

    vertices, triangles = [], []
    for k in range(MAX_LOOPS + 1):
        x, y = 150 + (k % 40) * 2.5, 100 + (k // 40) * 5
        vertices += [(x, y), (x + 1, y), (x, y + 1)]
        triangles.append((3 * k, 3 * k + 2, 3 * k + 1))  # counter-clockwise once y is up
    document, warnings = imported(svg(layer("front", kept_mesh_part(vertices, triangles))))
    assert document == imported(svg(layer("front", BODY)))[0]
    assert any(f"over {MAX_LOOPS:,} boundary loops" in w for w in warnings), warnings


# -- files that are not regular files ---------------------------------------------------------

@pytest.mark.parametrize("kind", ["/dev/zero", "link to /dev/zero", "fifo", "directory"])
def test_a_drawing_that_is_not_a_regular_file_is_refused_without_blocking(tmp_path, kind):
    """Verified, not a finding: `read_svg_file` refused these already; now also once open (no race)."""
    path = tmp_path / "drawing.svg"
    if kind == "/dev/zero":
        path = "/dev/zero"
    elif kind == "link to /dev/zero":
        path.symlink_to("/dev/zero")
    elif kind == "fifo":
        os.mkfifo(path)
    else:
        path.mkdir()
    out = tmp_path / "out.toon.json"
    res = cli("import", path, "-o", out)
    assert_cli_refused(res, f"{path}: ", "not a regular file", out)


def test_a_fifo_is_refused_once_open(tmp_path):
    """Was: a hang (open blocks for a writer) when the path is a FIFO by the time it is opened."""
    path = tmp_path / "drawing.svg"
    os.mkfifo(path)

    def read_past_the_check():
        os.path.isfile = lambda p: True  # in the child only: the check passes, so only the open can tell
        return [str(p) for p in rs.read_svg_file(path).problems]

    assert in_child(read_past_the_check) == [f"{path}: no such file (or not a regular file)"]


# -- the command line -------------------------------------------------------------------------

def test_the_import_command_gives_one_line_exit_1_and_writes_nothing(tmp_path):
    path = tmp_path / "many.svg"
    path.write_bytes(svg(layer("front", rects(10_000))))
    out = tmp_path / "many.toon.json"
    res = cli("import", path, "-o", out)
    assert_cli_refused(res, f"{path}:1: layer <g id='Lfront'>: ", f"over {rs.MAX_PARTS:,} shapes in one view", out)


def test_limits_are_far_above_the_largest_sample():
    """The parade sample (27 parts, 8 views), exported to a drawing, is far inside every limit."""
    from toon25d.authoring.export_svg import export_svg
    from toon25d.core import read_model

    REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    data = export_svg(read_model(os.path.join(REPO, "samples", "parade.toon.json")))
    drawing = rs.read_svg(data)
    assert not drawing.problems
    views = drawing.poses[0].views
    assert len(views) * 10 <= rs.MAX_VIEWS and sum(len(v.parts) for v in views) * 9 <= rs.MAX_DRAWN_PARTS
    assert max(len(v.parts) for v in views) * 9 <= rs.MAX_PARTS
    assert data.count(b"<") * 100 <= rs.MAX_TAGS and data.count(b"<") * 50 <= rs.MAX_ELEMENTS
    points = sum(len(p) for v in views for part in v.parts for p, _ in part.loops)
    assert points * 100 <= rs.MAX_DRAWING_POINTS
    assert max(sum(len(p) for p, _ in part.loops) for v in views for part in v.parts) * 100 <= rs.MAX_PART_POINTS
