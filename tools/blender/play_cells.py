"""Import toon25d files into Blender and read what it shows at chosen times of each animation.

Run with a Python that has the `bpy` module (``.venv-blender/bin/python``, see tools/setup.sh):

    .venv-blender/bin/python tools/blender/play_cells.py REQUEST.json OUT.npz

REQUEST.json is a list of files to play::

    [{"key": "robot", "glb": "/path/robot.glb",
      "parts": [["head", ["front", "side", "corrective.0"]], ...],   # node name, target names
      "plays": [{"animation": "view_grid:left_step", "times": [0.5, 12.5]}, ...]}, ...]

Each file is imported with the importer's default options into an empty scene. For each play the
animation's action is put on every part it animates, the scene goes to each time (in seconds: the
importer keys glTF time ``t`` at frame ``t * fps``) and the depsgraph is evaluated. OUT.npz holds,
for file KEY and play j (Blender's frame, z up; P parts, N times, T the most targets of a part)::

    KEY/j/translation (N, P, 3)   world translation of each part object
    KEY/j/rotation    (N, P, 4)   world rotation quaternion, w x y z (garbage where the scale is 0)
    KEY/j/scale       (N, P, 3)   the object's own (animated) scale
    KEY/j/weights     (N, P, T)   shape-key values by target name, NaN past a part's targets
    KEY/j/color       (N, P, 4)   the unlit material's linear emission color factor and alpha
    KEY/vertex_colors/i (n_i, 4)  part i's color attribute (COLOR_0, linear RGBA), where it has one
    KEY/vertex_colors_used/i ()   whether part i's material multiplies its factor by that attribute
    KEY/j/vertices/i  (N, n_i, 3) the evaluated mesh of part i, world space
    KEY/slider        (P, T, 2)   each shape key's slider_min, slider_max (Blender clamps to it)

plus ``version`` (Blender's version string) and ``fps``. A file that fails to import stops the run
with the importer's error on stderr and exit status 1.
"""
import json
import sys

import bpy
import numpy as np


def animated_ids():
    """Every datablock the importer may animate: objects, shape keys, material node trees."""
    ids = list(bpy.data.objects) + list(bpy.data.shape_keys)
    ids += [m.node_tree for m in bpy.data.materials if m.node_tree is not None]
    return [i for i in ids if i.animation_data is not None]


def play(animation):
    """Make a glTF animation the active action of every datablock it animates.

    The importer keeps each animation as a muted NLA track named after it on each datablock it
    animates (a per-datablock action in 4.2, one slotted action in 5.x). The track's strip action
    (and slot) become the active action, which Blender evaluates in scene frames; a datablock the
    animation leaves alone gets none.

    Parameters
    ----------
    animation : str
        The glTF animation's name (``view_grid`` or ``view_grid:<pose>``).
    """
    found = False
    for idb in animated_ids():
        ad = idb.animation_data
        track = ad.nla_tracks.get(animation)
        strip = track.strips[0] if track is not None and len(track.strips) else None
        ad.action = strip.action if strip is not None else None
        if strip is not None and hasattr(strip, "action_slot"):  # Blender 4.4+: slotted actions
            ad.action_slot = strip.action_slot
        found |= strip is not None
    if not found:
        raise SystemExit(f"play_cells: no NLA track named {animation!r}")


def emission_factor(emission):
    """The emission's color factor, and whether the vertex colors multiply it.

    The importer wires an unlit material's emission color as: the factor alone (a color on the
    socket); for a primitive with COLOR_0, the Vertex Color node's output, straight when the factor
    is white and still, else through a Mix node (MULTIPLY) whose second color is the factor (the
    one KHR_animation_pointer animates).

    Parameters
    ----------
    emission : bpy.types.ShaderNodeEmission

    Returns
    -------
    rgb : list of 3 float
        Linear RGB.
    vertex_colors : bool
    """
    socket = emission.inputs["Color"]
    if not socket.is_linked:
        return list(socket.default_value)[:3], False
    node = socket.links[0].from_node
    if node.type == "VERTEX_COLOR":
        return [1.0, 1.0, 1.0], True
    if node.type == "MIX" and node.blend_type == "MULTIPLY":
        a, b = node.inputs[6], node.inputs[7]
        uses = a.is_linked and a.links[0].from_node.type == "VERTEX_COLOR"
        return list(b.default_value)[:3], uses
    raise SystemExit(f"play_cells: {emission.id_data.name}: an emission color from a {node.type} node")


def vertex_colors(mesh):
    """The mesh's rendered color attribute per vertex (linear RGBA), or None without one.

    Parameters
    ----------
    mesh : bpy.types.Mesh

    Returns
    -------
    colors : (n, 4) float array or None
        The importer keeps COLOR_0 per face corner; a vertex's corners all hold its color.
    """
    index = mesh.color_attributes.render_color_index
    if index < 0 or not len(mesh.color_attributes):
        return None
    attr = mesh.color_attributes[index]
    values = np.empty(len(attr.data) * 4)
    attr.data.foreach_get("color", values)
    values = values.reshape(-1, 4)
    if attr.domain == "POINT":
        return values
    corner_vertex = np.empty(len(mesh.loops), dtype=np.int64)
    mesh.loops.foreach_get("vertex_index", corner_vertex)
    out = np.full((len(mesh.vertices), 4), np.nan)
    out[corner_vertex] = values
    return out


def unlit_color(material):
    """The color an imported unlit material shows now (its factor: vertex colors, where it uses
    them, multiply it).

    Parameters
    ----------
    material : bpy.types.Material

    Returns
    -------
    rgba : list of 4 float
        The emission color factor (linear RGB) and the alpha (the mix-with-transparent factor, 1 if
        none).
    """
    nodes = material.node_tree.nodes
    emission = next(n for n in nodes if n.type == "EMISSION")
    rgb, _ = emission_factor(emission)
    output = next(n for n in nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output)
    mix = output.inputs[0].links[0].from_node if output.inputs[0].is_linked else None
    # BLEND and MASK: [alpha] -> Mix(Transparent, unlit) -> output; OPAQUE: no alpha (the mix
    # there is the light-path trick, its factor linked to "Is Camera Ray").
    alpha = 1.0
    if mix is not None and mix.type == "MIX_SHADER" and not mix.inputs[0].is_linked:
        alpha = mix.inputs[0].default_value
    return rgb + [alpha]


def read_file(item, out):
    """Import one file, play its animations at the requested times and store what Blender shows.

    Parameters
    ----------
    item : dict
        One entry of the request (``key``, ``glb``, ``parts``, ``plays``).
    out : dict
        Filled with the arrays named in the module docstring.

    Returns
    -------
    fps : int
        The scene's frame rate (the importer's seconds-to-frames factor).
    """
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_scene.gltf(filepath=item["glb"])
    if result != {"FINISHED"}:
        raise SystemExit(f"play_cells: importing {item['glb']} returned {result}")
    scene = bpy.context.scene
    fps = scene.render.fps  # the importer keys time t at frame t * fps (fps_base is not used)
    objects = [bpy.data.objects[name] for name, _ in item["parts"]]
    keys = [[ob.data.shape_keys.key_blocks[t] for t in targets] if targets else []
            for ob, (_, targets) in zip(objects, item["parts"])]
    T = max([len(k) for k in keys] + [1])
    slider = np.full((len(objects), T, 2), np.nan)
    for i, kbs in enumerate(keys):
        for t, kb in enumerate(kbs):
            slider[i, t] = kb.slider_min, kb.slider_max
    out[f"{item['key']}/slider"] = slider
    for i, ob in enumerate(objects):
        emission = next(n for n in ob.material_slots[0].material.node_tree.nodes if n.type == "EMISSION")
        colors = vertex_colors(ob.data)
        out[f"{item['key']}/vertex_colors_used/{i}"] = np.array(emission_factor(emission)[1])
        if colors is not None:
            out[f"{item['key']}/vertex_colors/{i}"] = colors
    for j, p in enumerate(item["plays"]):
        play(p["animation"])
        N, P = len(p["times"]), len(objects)
        tr, rot, scale, color = np.zeros((N, P, 3)), np.zeros((N, P, 4)), np.zeros((N, P, 3)), np.zeros((N, P, 4))
        weights = np.full((N, P, T), np.nan)
        vertices = [[] for _ in objects]
        for n, t in enumerate(p["times"]):
            frame = t * fps
            scene.frame_set(int(np.floor(frame)), subframe=float(frame - np.floor(frame)))
            depsgraph = bpy.context.evaluated_depsgraph_get()
            for i, ob in enumerate(objects):
                ev = ob.evaluated_get(depsgraph)
                m = np.array(ev.matrix_world)
                loc, q, _ = ev.matrix_world.decompose()
                tr[n, i], rot[n, i], scale[n, i] = loc, q, ev.scale
                weights[n, i, :len(keys[i])] = [kb.value for kb in keys[i]]
                color[n, i] = unlit_color(ob.material_slots[0].material)
                mesh = ev.to_mesh()
                co = np.empty(len(mesh.vertices) * 3)
                mesh.vertices.foreach_get("co", co)
                ev.to_mesh_clear()
                co = co.reshape(-1, 3)
                vertices[i].append(co @ m[:3, :3].T + m[:3, 3])
        base = f"{item['key']}/{j}"
        out[f"{base}/translation"], out[f"{base}/rotation"], out[f"{base}/scale"] = tr, rot, scale
        out[f"{base}/weights"], out[f"{base}/color"] = weights, color
        for i, v in enumerate(vertices):
            out[f"{base}/vertices/{i}"] = np.stack(v)
    return fps


def main(argv):
    request_path, out_path = argv
    with open(request_path) as f:
        request = json.load(f)
    out = {"version": np.array(bpy.app.version_string)}
    for item in request:
        out["fps"] = np.array(read_file(item, out))
    np.savez(out_path, **out)


if __name__ == "__main__":
    main(sys.argv[1:])
