class_name Toon25DData
extends Resource
## A toon25d character's data, typed: its view tables, its part meshes and the
## layout the GPU renderer reads (Godot 4).
##
## Made from a toon25d .glb by the import extension (stored on the imported
## scene, so it is saved with it) or at run time by [method from_file] and
## [method from_bytes]. Everything is a packed array: a parade-sized character
## (27 parts, 684 cells) is about 0.5 MB and indexes without Variant boxing.
##
## The tables are the file's own animation samplers and color table (nothing is
## resampled). [method tables] gives them in the Dictionary form that
## view_table.gd evaluates (the node's NODES renderer and compute_view()).
##
## The GPU layout (docs/godot.md, "Crowds"): [member gpu_table] holds, for pose p
## and cell k, one record of [member gpu_record] RGBA texels: for part i at texel
## offset gpu_part_offset[i]: (x, y, z, roll radians), (r, g, b, a) sRGB with the
## alpha 0 where the part is hidden, then its morph weights four to a texel. The
## record of (p, k) starts at texel (p * cell_count + k) * gpu_record.
## [member mesh_deltas] holds every vertex's morph deltas, two targets (dx, dy)
## to a texel, the vertex's texels contiguous from its mesh_info delta base.

const TablesLoader = preload("tables_loader.gd")
const GltfTables = preload("gltf_tables.gd")

## Texels per row of the GPU textures (WebGL 2 and every desktop GPU allow 4096).
const TEXTURE_WIDTH = 4096
## The largest binary buffer the reader takes (the Python player's cap on a file).
const MAX_BUFFER_BYTES = 512 * 1024 * 1024
## The most morph targets a part may have for the GPU renderer (its vertex
## shader blends them in a fixed-size array); beyond it the node uses NODES.
const MAX_GPU_TARGETS = 64

@export var model: String = ""
## The file's part names, in part order.
@export var part_names: PackedStringArray
## Each part's node path under the model root (import) or its name (run time).
@export var part_paths: PackedStringArray
## Each part's morph target count.
@export var target_counts: PackedInt32Array
## Whether each part's material blends (alphaMode BLEND: it fades somewhere).
@export var part_blends: PackedByteArray
## The grid: per axis (yaw, pitch, roll) start, step (degrees), count, wrap.
@export var axis_start: PackedFloat64Array
@export var axis_step: PackedFloat64Array
@export var axis_count: PackedInt32Array
@export var axis_wrap: PackedByteArray
## Per axis: the refined axis's cell angles (empty for a regular axis).
@export var axis_values: Array[PackedFloat64Array] = []
## Per axis: the cells of the coarse nodes on a refined axis (empty otherwise).
@export var axis_coarse: Array[PackedInt32Array] = []
@export var roll_baked: bool = false
@export var cell_count: int = 0
@export var cell_duration: float = 1.0
@export var hidden_alpha: float = 0.0
## The pose timeline.
@export var pose_names: PackedStringArray
@export var pose_times: PackedFloat64Array
@export var loop: bool = false
@export var duration: float = 0.0
## Per pose and part (index pose * part_count + part): (cells + 1) * 3 translations,
## (cells + 1) rolls (radians), (cells + 1) * targets weights.
@export var translations: Array[PackedFloat32Array] = []
@export var rolls: Array[PackedFloat32Array] = []
@export var weights: Array[PackedFloat32Array] = []
## Per pose: the color table, 4 * cells * parts (sRGB, straight alpha, 0 where hidden).
@export var colors: Array[PackedFloat32Array] = []
## The file's root node's own transform (the in-plane roll turns it).
@export var root_transform: Transform3D = Transform3D.IDENTITY
## Every part's mesh, parts contiguous in part order: rest positions (x, y), per
## vertex (part, delta base texel, target count, 0), triangles (global indices).
@export var mesh_rest: PackedVector2Array
@export var mesh_info: PackedInt32Array
@export var mesh_indices: PackedInt32Array
## Per vertex: the mesh's COLOR_0 (linear RGBA, alpha 1 for a VEC3), which the part's
## color multiplies (glTF's base color factor times COLOR_0); white where a part has none.
@export var mesh_colors: PackedColorArray
## Whether each part's mesh has COLOR_0.
@export var part_vertex_colors: PackedByteArray
## Morph deltas, 4 floats a texel (see the class description).
@export var mesh_deltas: PackedFloat32Array
## The GPU table (see the class description) and its layout.
@export var gpu_table: PackedFloat32Array
@export var gpu_record: int = 0
@export var gpu_part_offset: PackedInt32Array
## A box holding every part at every cell (its mesh morphed and turned at most
## as far as its own radius): the GPU mesh's culling box.
@export var bounds: AABB

## What the GPU renderer built from this data (gpu_character.gd; not saved).
var gpu_cache: Dictionary = {}
var _tables: Dictionary = {}


## The number of parts.
func part_count() -> int:
	return part_names.size()


## Part paths for a scene that Godot made without the import extension: each part
## node is the model root's child named after the part (as Godot names it).
func use_part_names_as_paths() -> void:
	var paths := PackedStringArray()
	for n in part_names:
		paths.append(n.validate_node_name())
	part_paths = paths


## Whether the GPU renderer can play this character ("" or why not).
func gpu_problem() -> String:
	for i in range(target_counts.size()):
		if target_counts[i] > MAX_GPU_TARGETS:
			return (
				"part %s has %d morph targets (the GPU renderer blends at most %d)"
				% [part_names[i], target_counts[i], MAX_GPU_TARGETS]
			)
	if mesh_rest.size() == 0:
		return "no part meshes"
	return ""


## The tables as view_table.gd takes them (built once, then cached).
func tables() -> Dictionary:
	if not _tables.is_empty():
		return _tables
	var axes: Array = []
	for a in range(3):
		var axis: Dictionary = {
			"start": axis_start[a],
			"step": axis_step[a],
			"count": axis_count[a],
			"wrap": axis_wrap[a] != 0,
		}
		if axis_values[a].size() > 0:
			axis["values"] = Array(axis_values[a])
			axis["coarse"] = Array(axis_coarse[a])
		axes.append(axis)
	var n_parts: int = part_count()
	var poses: Array = []
	for p in range(pose_times.size()):
		poses.append(
			{
				"name": pose_names[p],
				"translation": translations.slice(p * n_parts, (p + 1) * n_parts),
				"roll": rolls.slice(p * n_parts, (p + 1) * n_parts),
				"weights": weights.slice(p * n_parts, (p + 1) * n_parts),
				"colors": colors[p],
			}
		)
	_tables = {
		"model": model,
		"axes": axes,
		"roll_baked": roll_baked,
		"cell_count": cell_count,
		"cell_duration": cell_duration,
		"hidden_alpha": hidden_alpha,
		"part_count": n_parts,
		"part_names": Array(part_names),
		"part_paths": Array(part_paths),
		"target_counts": Array(target_counts),
		"pose_times": Array(pose_times),
		"loop": loop,
		"duration": duration,
		"poses": poses,
	}
	return _tables


## The data of a toon25d .glb file (res://, user:// or a file system path), or
## a String saying what is wrong (located: the path, then the problem).
static func from_file(path: String) -> Variant:
	if not FileAccess.file_exists(path):
		return "%s: no such file" % path
	var got: Variant = from_bytes(FileAccess.get_file_as_bytes(path))
	if got is String:
		return "%s: %s" % [path, got]
	return got


## The data of a toon25d .glb file's bytes, or a String saying what is wrong.
static func from_bytes(data: PackedByteArray) -> Variant:
	if data.size() >= 12 and data.decode_u32(4) != 2:
		return "GLB version %d: this reader knows version 2" % data.decode_u32(4)
	if data.size() >= 12 and data.decode_u32(8) != data.size():
		return "the GLB header says %d bytes, the file has %d" % [data.decode_u32(8), data.size()]
	var glb: Dictionary = GltfTables.split_glb(data)
	if glb.has("error"):
		return str(glb["error"])
	var gltf: Variant = JSON.parse_string(glb["json_text"])
	if typeof(gltf) != TYPE_DICTIONARY:
		return "the JSON chunk does not parse"
	var bin: PackedByteArray = PackedByteArray()
	if glb["bin"] != null:
		bin = glb["bin"]
	return from_gltf(gltf, bin)


## The data of a parsed glTF document and the bytes of its buffer 0, or a
## String saying what is wrong.
static func from_gltf(gltf: Dictionary, bin: PackedByteArray) -> Variant:
	var why: String = _structure_problem(gltf)
	if why != "":
		return why
	var t: Dictionary = TablesLoader.read(gltf, bin)
	if t.has("error"):
		return str(t["error"])
	var d := Toon25DData.new()
	why = d._set_tables(t)
	if why == "":
		why = d._set_meshes(gltf, bin, t)
	if why != "":
		return why
	d._set_gpu_table()
	return d


# What the reader checks besides what it reads (a player's structural rules, as the Python
# and web loaders check them): the glTF version, required extensions, the grid's roll mode
# and yaw wrap, STEP samplers, a node tree without cycles or shared children. Metadata that
# a player does not read (generator, fidelity, key-view records) is not checked here.
# gdlint: disable=max-returns
static func _structure_problem(gltf: Dictionary) -> String:
	var asset: Variant = gltf.get("asset", {})
	if typeof(asset) != TYPE_DICTIONARY or not str(asset.get("version", "")).begins_with("2."):
		return "asset.version: not a glTF 2 file"
	for r in gltf.get("extensionsRequired", []):
		if str(r) != "KHR_materials_unlit":
			return "extensionsRequired: requires %s, which this reader does not support" % str(r)
	var ext: Dictionary = GltfTables.extension_of(gltf)
	if ext.is_empty():
		return ""  # the tables reader says so
	if not ["baked", "inPlane"].has(str(ext.get("rollMode", ""))):
		return "%s.rollMode: expected baked or inPlane" % GltfTables.EXTENSION
	var x: String = GltfTables.EXTENSION
	var axes: Variant = ext.get("axes", {})
	if typeof(axes) == TYPE_DICTIONARY:
		for name in ["yaw", "pitch", "roll"]:
			if typeof(axes.get(name)) == TYPE_DICTIONARY:
				if typeof(axes[name].get("wrap")) != TYPE_BOOL:
					return "%s.axes.%s.wrap: expected true or false" % [x, name]
		if typeof(axes.get("yaw")) == TYPE_DICTIONARY and not axes["yaw"]["wrap"]:
			return "%s.axes.yaw.wrap: the yaw axis must wrap" % x
	# The fields a player reads, typed and in range.
	var hidden: Variant = ext.get("hiddenAlpha")
	if not (hidden is float or hidden is int) or hidden < 0.0 or hidden > 1.0:
		return "%s.hiddenAlpha: expected a number from 0 to 1" % x
	if typeof(ext.get("loop", false)) != TYPE_BOOL:
		return "%s.loop: expected true or false" % x
	var dur: Variant = ext.get("duration", 0.0)
	if not (dur is float or dur is int) or dur < 0.0:
		return "%s.duration: expected a number of at least 0" % x
	var cell_s: Variant = ext.get("cellDuration", 1.0)
	if not (cell_s is float or cell_s is int) or not cell_s > 0.0:
		return "%s.cellDuration: expected a number over 0" % x
	if typeof(ext.get("poses")) != TYPE_ARRAY or ext["poses"].is_empty():
		return "%s.poses: expected at least one pose" % x
	var buffers: Array = gltf.get("buffers", [])
	if buffers.size() > 0 and typeof(buffers[0]) == TYPE_DICTIONARY and not buffers[0].has("uri"):
		var length: Variant = buffers[0].get("byteLength", 0)
		if not (length is float or length is int) or length < 0 or length > MAX_BUFFER_BYTES:
			return "buffers[0].byteLength: not a length this reader takes"
	var animations: Array = gltf.get("animations", [])
	for a in range(animations.size()):
		var samplers: Array = animations[a].get("samplers", [])
		for i in range(samplers.size()):
			if str(samplers[i].get("interpolation", "LINEAR")) != "STEP":
				return "animations[%d].samplers[%d]: not STEP (the view tables are steps)" % [a, i]
	var nodes: Array = gltf.get("nodes", [])
	var parent: Dictionary = {}
	for n in range(nodes.size()):
		for c in nodes[n].get("children", []):
			var child: int = int(c)
			if child < 0 or child >= nodes.size():
				return "nodes[%d].children: node %d does not exist" % [n, child]
			if parent.has(child):
				return "nodes[%d].children: node %d already has a parent" % [n, child]
			parent[child] = n
	for n in range(nodes.size()):
		var seen: int = 0
		var at: int = n
		while parent.has(at):
			at = int(parent[at])
			seen += 1
			if seen > nodes.size():
				return "nodes[%d]: its parents make a cycle" % n
	return ""


func _set_tables(t: Dictionary) -> String:
	model = str(t["model"])
	part_names = PackedStringArray(t["part_names"])
	part_paths = PackedStringArray(t["part_names"])
	target_counts = PackedInt32Array(t["target_counts"])
	axis_start = PackedFloat64Array()
	axis_step = PackedFloat64Array()
	axis_count = PackedInt32Array()
	axis_wrap = PackedByteArray()
	axis_values = []
	axis_coarse = []
	for axis in t["axes"]:
		axis_start.append(float(axis["start"]))
		axis_step.append(float(axis["step"]))
		axis_count.append(int(axis["count"]))
		axis_wrap.append(1 if axis["wrap"] else 0)
		axis_values.append(PackedFloat64Array(axis.get("values", [])))
		axis_coarse.append(PackedInt32Array(axis.get("coarse", [])))
	roll_baked = bool(t["roll_baked"])
	cell_count = int(t["cell_count"])
	cell_duration = float(t["cell_duration"])
	hidden_alpha = float(t["hidden_alpha"])
	pose_times = PackedFloat64Array(t["pose_times"])
	loop = bool(t["loop"])
	duration = float(t["duration"])
	pose_names = PackedStringArray()
	translations = []
	rolls = []
	weights = []
	colors = []
	for pose in t["poses"]:
		pose_names.append(str(pose["name"]))
		for i in range(part_names.size()):
			translations.append(PackedFloat32Array(pose["translation"][i]))
			rolls.append(PackedFloat32Array(pose["roll"][i]))
			weights.append(PackedFloat32Array(pose["weights"][i]))
		colors.append(PackedFloat32Array(pose["colors"]))
	return ""


# The part meshes (POSITION, indices, POSITION morph targets) into the mesh_* arrays.
# gdlint: disable=max-returns
func _set_meshes(gltf: Dictionary, bin: PackedByteArray, t: Dictionary) -> String:
	var nodes: Array = gltf.get("nodes", [])
	var meshes: Array = gltf.get("meshes", [])
	var materials: Array = gltf.get("materials", [])
	var root: int = int(t["root"])
	if root < 0 or root >= nodes.size():
		return "the root node %d does not exist" % root
	root_transform = _node_transform(nodes[root])
	mesh_rest = PackedVector2Array()
	mesh_info = PackedInt32Array()
	mesh_indices = PackedInt32Array()
	mesh_deltas = PackedFloat32Array()
	mesh_colors = PackedColorArray()
	part_blends = PackedByteArray()
	part_vertex_colors = PackedByteArray()
	var reach: float = 0.0
	for i in range(part_names.size()):
		var where: String = "part %s" % part_names[i]
		var node_index: int = int(t["part_nodes"][i])
		if node_index < 0 or node_index >= nodes.size():
			return "%s: its node %d does not exist" % [where, node_index]
		var node: Dictionary = nodes[node_index]
		if not node.has("mesh"):
			part_blends.append(0)
			part_vertex_colors.append(0)
			continue
		var mi: int = int(node["mesh"])
		if mi < 0 or mi >= meshes.size() or meshes[mi].get("primitives", []).size() != 1:
			return "%s: its mesh %d is not one primitive" % [where, mi]
		var prim: Dictionary = meshes[mi]["primitives"][0]
		var blend: bool = false
		var mat: int = int(prim.get("material", -1))
		if mat >= 0 and mat < materials.size():
			blend = str(materials[mat].get("alphaMode", "OPAQUE")) == "BLEND"
		part_blends.append(1 if blend else 0)
		var pos: Variant = TablesLoader.decode(gltf, bin, int(prim["attributes"].get("POSITION", -1)))
		var idx: Variant = GltfTables.decode_accessor(gltf, bin, int(prim.get("indices", -1)))
		if pos == null or idx == null:
			return "%s: its POSITION or indices accessor is missing or out of its buffer" % where
		var n: int = pos.size() / 3
		var vertex_colors: Variant = _vertex_colors(gltf, bin, prim, n)
		if vertex_colors is String:
			return "%s: %s" % [where, vertex_colors]
		var colored: bool = vertex_colors is PackedColorArray
		part_vertex_colors.append(1 if colored else 0)
		var targets: Array = prim.get("targets", [])
		var n_targets: int = target_counts[i]
		if targets.size() != n_targets:
			return "%s: its mesh has %d morph targets, the tables %d" % [where, targets.size(), n_targets]
		var deltas: Array = []
		for target in targets:
			var d: Variant = TablesLoader.decode(gltf, bin, int(target.get("POSITION", -1)))
			if d == null or d.size() != pos.size():
				return "%s: a morph target's POSITION accessor is missing or the wrong size" % where
			deltas.append(d)
		var v0: int = mesh_rest.size()
		var pairs: int = (n_targets + 1) / 2
		for v in range(n):
			var x: float = pos[3 * v]
			var y: float = pos[3 * v + 1]
			if not (is_finite(x) and is_finite(y)):
				return "%s: vertex %d is not a finite number" % [where, v]
			mesh_rest.append(Vector2(x, y))
			mesh_colors.append(vertex_colors[v] if colored else Color.WHITE)
			mesh_info.append(i)
			mesh_info.append(mesh_deltas.size() / 4)
			mesh_info.append(n_targets)
			mesh_info.append(0)
			var r2: float = x * x + y * y
			for g in range(pairs):
				var da: Variant = deltas[2 * g]
				mesh_deltas.append(da[3 * v])
				mesh_deltas.append(da[3 * v + 1])
				if 2 * g + 1 < n_targets:
					var db: Variant = deltas[2 * g + 1]
					mesh_deltas.append(db[3 * v])
					mesh_deltas.append(db[3 * v + 1])
				else:
					mesh_deltas.append(0.0)
					mesh_deltas.append(0.0)
			# Morph weights are convex-ish but not bounded: take every target at weight 1.
			var dx: float = 0.0
			var dy: float = 0.0
			for dd in deltas:
				dx += absf(dd[3 * v])
				dy += absf(dd[3 * v + 1])
			reach = maxf(reach, sqrt(r2) + sqrt(dx * dx + dy * dy))
		for k in range(idx.size()):
			var j: int = int(idx[k])
			if j < 0 or j >= n:
				return "%s: triangle index %d is out of its %d vertices" % [where, j, n]
			mesh_indices.append(v0 + j)
	bounds = _table_bounds(reach)
	return ""


# A primitive's COLOR_0 as n Colors (linear RGBA, alpha 1 for a VEC3), null without one, or a
# String saying what is wrong (the Python loader's checks: VEC3 or VEC4 of floats or normalized
# unsigned bytes or shorts, one per vertex, in 0..1).
static func _vertex_colors(
	gltf: Dictionary, bin: PackedByteArray, prim: Dictionary, n: int
) -> Variant:
	var attributes: Dictionary = prim.get("attributes", {})
	if not attributes.has("COLOR_0"):
		return null
	var index: int = int(attributes["COLOR_0"])
	var accessors: Array = gltf.get("accessors", [])
	if index < 0 or index >= accessors.size():
		return "its COLOR_0 accessor %d does not exist" % index
	var acc: Dictionary = accessors[index]
	var comps: int = 3 if str(acc.get("type", "")) == "VEC3" else 4
	var ctype: int = int(acc.get("componentType", 0))
	if not ["VEC3", "VEC4"].has(str(acc.get("type", ""))) or int(acc.get("count", 0)) != n:
		return "its COLOR_0 is not one VEC3 or VEC4 per vertex"
	var normalized: bool = acc.get("normalized", false)
	if not (ctype == 5126 and not normalized or (ctype == 5121 or ctype == 5123) and normalized):
		return "its COLOR_0 is neither floats nor normalized unsigned bytes or shorts"
	var values: Variant = TablesLoader.decode(gltf, bin, index)
	if values == null or values.size() != n * comps:
		return "its COLOR_0 accessor is out of its buffer"
	var out := PackedColorArray()
	out.resize(n)
	for v in range(n):
		var c := Color(1.0, 1.0, 1.0, 1.0)
		for k in range(comps):
			var x: float = values[comps * v + k]
			if not (x >= -1e-6 and x <= 1.0 + 1e-6):
				return "its COLOR_0 must lie in 0..1"
			c[k] = clampf(x, 0.0, 1.0)
		out[v] = c
	return out


# A box around every part's anchor at every cell, grown by the farthest a vertex reaches.
func _table_bounds(reach: float) -> AABB:
	var lo := Vector3(INF, INF, INF)
	var hi := Vector3(-INF, -INF, -INF)
	for tr in translations:
		for k in range(0, tr.size(), 3):
			var p := Vector3(tr[k], tr[k + 1], tr[k + 2])
			lo = lo.min(p)
			hi = hi.max(p)
	if lo.x > hi.x:
		return AABB()
	var grow := Vector3(reach, reach, 0.0)
	var box := AABB(lo - grow, hi - lo + 2.0 * grow)
	# The in-plane roll turns the root about its origin: a box that holds every turn.
	var r: float = maxf(box.position.length(), box.end.length())
	var flat := AABB(Vector3(-r, -r, lo.z), Vector3(2.0 * r, 2.0 * r, hi.z - lo.z))
	return root_transform * (flat if not roll_baked else box)


func _set_gpu_table() -> void:
	var n_parts: int = part_count()
	gpu_part_offset = PackedInt32Array()
	gpu_record = 0
	for i in range(n_parts):
		gpu_part_offset.append(gpu_record)
		gpu_record += 2 + (target_counts[i] + 3) / 4
	var n_poses: int = pose_times.size()
	var texels: int = n_poses * cell_count * gpu_record
	var rows: int = maxi(1, (texels + TEXTURE_WIDTH - 1) / TEXTURE_WIDTH)
	gpu_table = PackedFloat32Array()
	gpu_table.resize(rows * TEXTURE_WIDTH * 4)
	for p in range(n_poses):
		var co: PackedFloat32Array = colors[p]
		for i in range(n_parts):
			var tr: PackedFloat32Array = translations[p * n_parts + i]
			var ro: PackedFloat32Array = rolls[p * n_parts + i]
			var we: PackedFloat32Array = weights[p * n_parts + i]
			var n_targets: int = target_counts[i]
			for k in range(cell_count):
				var o: int = 4 * ((p * cell_count + k) * gpu_record + gpu_part_offset[i])
				gpu_table[o] = tr[3 * k]
				gpu_table[o + 1] = tr[3 * k + 1]
				gpu_table[o + 2] = tr[3 * k + 2]
				gpu_table[o + 3] = ro[k]
				var c: int = 4 * (k * n_parts + i)
				gpu_table[o + 4] = co[c]
				gpu_table[o + 5] = co[c + 1]
				gpu_table[o + 6] = co[c + 2]
				gpu_table[o + 7] = co[c + 3]
				var wb: int = n_targets * k
				for tt in range(n_targets):
					gpu_table[o + 8 + tt] = we[wb + tt]


static func _node_transform(node: Dictionary) -> Transform3D:
	if node.has("matrix"):
		var m: Array = node["matrix"]
		if m.size() == 16:
			return Transform3D(
				Vector3(m[0], m[1], m[2]),
				Vector3(m[4], m[5], m[6]),
				Vector3(m[8], m[9], m[10]),
				Vector3(m[12], m[13], m[14])
			)
	var xf := Transform3D.IDENTITY
	var s: Array = node.get("scale", [1, 1, 1])
	var r: Array = node.get("rotation", [0, 0, 0, 1])
	var tr: Array = node.get("translation", [0, 0, 0])
	xf.basis = Basis(Quaternion(r[0], r[1], r[2], r[3])) * Basis.from_scale(Vector3(s[0], s[1], s[2]))
	xf.origin = Vector3(tr[0], tr[1], tr[2])
	return xf
