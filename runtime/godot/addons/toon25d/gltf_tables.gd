# toon25d view tables read from a glTF document (docs/file-format.md sections 3 and 4).
#
# Input: the parsed glTF JSON (a Dictionary) and the bytes of buffer 0 (a GLB's
# BIN chunk). Output: the tables Dictionary that view_table.gd plays, or
# {"error": "..."} when the file is not a toon25d file this reader knows.
#
# Like view_table.gd it has no `extends` and parses in Godot 3 and Godot 4; the
# only engine class it uses is StreamPeerBuffer, which both have with the same
# methods. The per-part arrays are the animation samplers' outputs as they are
# in the file ((cells + 1) keys; key k holds cell k), so the tables are exact:
# nothing is resampled, whatever the engine's animation import does.
#
# A caller with a faster decoder (Godot 4: PackedByteArray.to_float32_array)
# can decode the accessors itself: needed_accessors() lists them, build() takes
# {accessor index: float array}.

const EXTENSION = "TOON25D_view_grid"
const VERSION = 1
const GLB_MAGIC = 0x46546C67
const CHUNK_JSON = 0x4E4F534A
const CHUNK_BIN = 0x004E4942
const COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
const COMPONENT_BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
# Degrees: how close a refined axis's value must be to a coarse node to be it.
const NODE_TOLERANCE = 1e-6


static func _error(message: String) -> Dictionary:
	return {"error": message}


# Splits a .glb file's bytes: {"json_text", "bin"} or {"error"}. The caller parses
# the JSON text (JSON.parse in Godot 3, JSON.parse_string in Godot 4).
static func split_glb(data) -> Dictionary:
	var size: int = data.size()
	if size < 20:
		return _error("not a GLB file (%d bytes)" % size)
	var spb := StreamPeerBuffer.new()
	spb.data_array = data
	if spb.get_u32() != GLB_MAGIC:
		return _error("not a GLB file (bad magic)")
	spb.get_u32()
	var length: int = int(spb.get_u32())
	if length > size:
		return _error("truncated GLB file (%d of %d bytes)" % [size, length])
	var json_text: String = ""
	var bin = null
	var have_bin: bool = false
	var pos: int = 12
	while pos + 8 <= length:
		spb.seek(pos)
		var chunk_length: int = int(spb.get_u32())
		var chunk_type: int = int(spb.get_u32())
		if pos + 8 + chunk_length > length:
			return _error("truncated GLB chunk at byte %d" % pos)
		var got: Array = spb.get_data(chunk_length)
		if chunk_type == CHUNK_JSON:
			json_text = got[1].get_string_from_utf8()
		elif chunk_type == CHUNK_BIN and not have_bin:
			bin = got[1]
			have_bin = true
		pos += 8 + chunk_length
	if json_text == "":
		return _error("GLB file without a JSON chunk")
	return {"json_text": json_text, "bin": bin}


# The extension object, or an empty Dictionary.
static func extension_of(gltf: Dictionary) -> Dictionary:
	var exts = gltf.get("extensions", {})
	if typeof(exts) != TYPE_DICTIONARY or not exts.has(EXTENSION):
		return {}
	return exts[EXTENSION]


# {animation index: {node index: {path: output accessor index}}} for the poses' animations.
static func _channels(gltf: Dictionary, ext: Dictionary) -> Dictionary:
	var out: Dictionary = {}
	var animations: Array = gltf.get("animations", [])
	for pose in ext["poses"]:
		var a: int = int(pose["animation"])
		var by_node: Dictionary = {}
		if a >= 0 and a < animations.size():
			var anim: Dictionary = animations[a]
			var samplers: Array = anim.get("samplers", [])
			for ch in anim.get("channels", []):
				var target: Dictionary = ch.get("target", {})
				if not target.has("node"):
					continue
				var node: int = int(target["node"])
				if not by_node.has(node):
					by_node[node] = {}
				var s: int = int(ch["sampler"])
				if s >= 0 and s < samplers.size():
					by_node[node][str(target.get("path", ""))] = int(samplers[s]["output"])
		out[a] = by_node
	return out


# The accessor indices build() needs, or {"error"}.
static func needed_accessors(gltf: Dictionary) -> Dictionary:
	var ext: Dictionary = extension_of(gltf)
	if ext.size() == 0:
		return _error("no %s extension: not a toon25d file" % EXTENSION)
	if int(ext.get("version", 0)) != VERSION:
		return _error(
			(
				"%s version %s: this reader knows version %d"
				% [EXTENSION, str(ext.get("version")), VERSION]
			)
		)
	var channels: Dictionary = _channels(gltf, ext)
	var needed: Array = []
	for pose in ext["poses"]:
		var by_node: Dictionary = channels[int(pose["animation"])]
		for part in ext["parts"]:
			var node: int = int(part["node"])
			if not by_node.has(node):
				return _error(
					(
						"part %s: no channels in animation %d"
						% [str(part["name"]), int(pose["animation"])]
					)
				)
			for path in ["translation", "rotation", "scale", "weights"]:
				if not by_node[node].has(path):
					return _error(
						(
							"part %s: no %s channel in animation %d"
							% [str(part["name"]), path, int(pose["animation"])]
						)
					)
				needed.append(int(by_node[node][path]))
		needed.append(int(pose["colors"]))
	var unique: Array = []
	for a in needed:
		if not unique.has(a):
			unique.append(a)
	return {"accessors": unique}


# One accessor's values as a flat Array of floats (normalized integers scaled
# to 0..1 or -1..1), or null for a missing, sparse or out-of-bounds accessor.
static func decode_accessor(gltf: Dictionary, bin, index: int):
	var accessors: Array = gltf.get("accessors", [])
	if index < 0 or index >= accessors.size():
		return null
	var acc: Dictionary = accessors[index]
	var comps: int = int(COMPONENTS.get(str(acc.get("type", "")), 0))
	var ctype: int = int(acc.get("componentType", 0))
	var count: int = int(acc.get("count", 0))
	if comps == 0 or not COMPONENT_BYTES.has(ctype) or acc.has("sparse"):
		return null
	var n: int = count * comps
	var out: Array = []
	out.resize(n)
	if not acc.has("bufferView"):
		for i in range(n):
			out[i] = 0.0
		return out
	var views: Array = gltf.get("bufferViews", [])
	var vi: int = int(acc["bufferView"])
	if vi < 0 or vi >= views.size() or typeof(bin) == TYPE_NIL:
		return null
	var view: Dictionary = views[vi]
	if int(view.get("buffer", 0)) != 0:
		return null
	var csize: int = int(COMPONENT_BYTES[ctype])
	var stride: int = int(view.get("byteStride", comps * csize))
	var start: int = int(view.get("byteOffset", 0)) + int(acc.get("byteOffset", 0))
	if count > 0 and start + (count - 1) * stride + comps * csize > bin.size():
		return null
	var normalized: bool = acc.get("normalized", false)
	var spb := StreamPeerBuffer.new()
	spb.data_array = bin
	var o: int = 0
	for e in range(count):
		spb.seek(start + e * stride)
		for c in range(comps):
			var v: float = 0.0
			if ctype == 5126:
				v = spb.get_float()
			elif ctype == 5123:
				v = float(spb.get_u16())
				if normalized:
					v /= 65535.0
			elif ctype == 5121:
				v = float(spb.get_u8())
				if normalized:
					v /= 255.0
			elif ctype == 5122:
				v = float(spb.get_16())
				if normalized:
					v = v / 32767.0
					if v < -1.0:
						v = -1.0
			elif ctype == 5120:
				v = float(spb.get_8())
				if normalized:
					v = v / 127.0
					if v < -1.0:
						v = -1.0
			else:
				v = float(spb.get_u32())
			out[o] = v
			o += 1
	return out


# One grid axis from its JSON object: {"start", "step", "count", "wrap"} (cell i
# at start + i * step), and on a refined axis (one with "values") also "values"
# (cell i's angle, degrees) and "coarse" (coarse[m]: the index of the coarse node
# start + m * step), after the format's rules; {"error"} if they are broken.
static func axis_of(ax: Dictionary) -> Dictionary:
	var axis: Dictionary = {
		"start": float(ax["start"]),
		"step": float(ax["step"]),
		"count": int(ax["count"]),
		"wrap": bool(ax["wrap"])
	}
	if not ax.has("values"):
		return axis
	var why: String = _refine_axis(axis, ax["values"])
	if why != "":
		return _error(why)
	return axis


# Adds "values" and "coarse" to a refined axis; "" or what is wrong.
static func _refine_axis(axis: Dictionary, values_json) -> String:
	if typeof(values_json) != TYPE_ARRAY:
		return "not a list"
	var start: float = float(axis["start"])
	var step: float = float(axis["step"])
	var count: int = int(axis["count"])
	var values: Array = []
	for v in values_json:
		values.append(float(v))
	if values.size() != count:
		return "%d values, but count is %d (one value per cell)" % [values.size(), count]
	if not step > 0.0:
		return "the axis's step is not over 0"
	if float(values[0]) != start:
		return "values[0] is not the start %s" % str(start)
	for i in range(1, count):
		if not float(values[i]) > float(values[i - 1]):
			return "values must increase (values[%d])" % i
	var last: float = float(values[count - 1])
	var n_coarse: int = 0
	if axis["wrap"]:
		if not last < start + 360.0:
			return "a wrapping axis's values must stay under start + 360"
		n_coarse = int(round(360.0 / step))
		if abs(n_coarse * step - 360.0) > 1e-6:
			return "a wrapping axis must cover 360 degrees"
	else:
		n_coarse = int(round((last - start) / step)) + 1
		if abs(last - (start + (n_coarse - 1) * step)) > NODE_TOLERANCE:
			return "the last value is not a coarse node"
	var coarse: Array = []
	var i: int = 0
	for m in range(n_coarse):
		var node: float = start + m * step
		while i < count and float(values[i]) < node - NODE_TOLERANCE:
			i += 1
		if i + 1 < count and abs(float(values[i + 1]) - node) < abs(float(values[i]) - node):
			i += 1  # two values within the tolerance: the nearer is the node
		if i >= count or abs(float(values[i]) - node) > NODE_TOLERANCE:
			return "the coarse node %s is not one of the values" % str(node)
		coarse.append(i)
	axis["values"] = values
	axis["coarse"] = coarse
	return ""


# The tables from the JSON and every needed accessor decoded ({index: floats}).
static func build(gltf: Dictionary, decoded: Dictionary) -> Dictionary:
	var ext: Dictionary = extension_of(gltf)
	var need: Dictionary = needed_accessors(gltf)
	if need.has("error"):
		return need
	for a in need["accessors"]:
		if not decoded.has(a) or typeof(decoded[a]) == TYPE_NIL:
			return _error("accessor %d: missing, sparse or out of its buffer" % a)
	var cells: int = int(ext["cellCount"])
	var keys: int = cells + 1
	var axes: Array = []
	for name in ["yaw", "pitch", "roll"]:
		var axis: Dictionary = axis_of(ext["axes"][name])
		if axis.has("error"):
			return _error("axes.%s.values: %s" % [name, axis["error"]])
		axes.append(axis)
	if int(axes[0]["count"]) * int(axes[1]["count"]) * int(axes[2]["count"]) != cells:
		return _error("cellCount %d is not the product of the axes' counts" % cells)
	var parts: Array = ext["parts"]
	var n_parts: int = parts.size()
	var names: Array = []
	var nodes: Array = []
	var counts: Array = []
	var channels: Dictionary = _channels(gltf, ext)
	var poses: Array = []
	var times: Array = []
	var rolls_by_accessor: Dictionary = {}
	for pose in ext["poses"]:
		var by_node: Dictionary = channels[int(pose["animation"])]
		var translation: Array = []
		var roll: Array = []
		var weights: Array = []
		for i in range(n_parts):
			var ch: Dictionary = by_node[int(parts[i]["node"])]
			var tr = decoded[int(ch["translation"])]
			var ro_index: int = int(ch["rotation"])
			var we = decoded[int(ch["weights"])]
			if tr.size() < 3 * cells or decoded[ro_index].size() < 4 * cells:
				return _error(
					"part %s: its channels have fewer than %d keys" % [str(parts[i]["name"]), cells]
				)
			if not rolls_by_accessor.has(ro_index):
				var q = decoded[ro_index]
				var r: Array = []
				r.resize(keys)
				for k in range(keys):
					if 4 * k + 3 < q.size():
						# The rotation is about +Z: q = (0, 0, sin(roll/2), cos(roll/2)).
						r[k] = 2.0 * atan2(q[4 * k + 2], q[4 * k + 3])
					else:
						r[k] = r[k - 1]
				rolls_by_accessor[ro_index] = r
			var n_targets: int = (
				int(parts[i].get("keyTargets", 0)) + int(parts[i].get("correctives", 0))
			)
			if we.size() != n_targets * keys and we.size() != n_targets * cells:
				return _error(
					(
						"part %s: its weights channel has %d values, expected %d morph weights per key"
						% [str(parts[i]["name"]), we.size(), n_targets]
					)
				)
			if poses.size() == 0:
				names.append(str(parts[i]["name"]))
				nodes.append(int(parts[i]["node"]))
				counts.append(n_targets)
			elif int(counts[i]) != n_targets:
				return _error(
					"part %s: poses disagree on the morph target count" % str(parts[i]["name"])
				)
			translation.append(tr)
			roll.append(rolls_by_accessor[ro_index])
			weights.append(we)
		var colors = decoded[int(pose["colors"])]
		if colors.size() < 4 * cells * n_parts:
			var msg: String = "pose %s: the color table has %d values, expected %d"
			return _error(msg % [str(pose["name"]), colors.size(), 4 * cells * n_parts])
		# Where a part's scale track hides it, its alpha counts as 0 (visibility is
		# the blended alpha over hiddenAlpha, and a hidden cell adds no alpha).
		for i in range(n_parts):
			var sc = decoded[int(by_node[int(parts[i]["node"])]["scale"])]
			if sc.size() < 3 * cells:
				return _error("part %s: its scale channel is too short" % str(parts[i]["name"]))
			for k in range(cells):
				if sc[3 * k] < 0.5:
					colors[4 * (k * n_parts + i) + 3] = 0.0
		poses.append(
			{
				"name": str(pose["name"]),
				"translation": translation,
				"roll": roll,
				"weights": weights,
				"colors": colors
			}
		)
		times.append(float(pose["time"]))
	return {
		"version": int(ext["version"]),
		"model": str(ext.get("model", "")),
		"root": int(ext["root"]),
		"axes": axes,
		"roll_baked": str(ext["rollMode"]) == "baked",
		"cell_count": cells,
		"cell_duration": float(ext.get("cellDuration", 1.0)),
		"hidden_alpha": float(ext["hiddenAlpha"]),
		"part_count": n_parts,
		"part_names": names,
		"part_nodes": nodes,
		"target_counts": counts,
		"pose_times": times,
		"loop": bool(ext.get("loop", false)),
		"duration": float(ext.get("duration", 0.0)),
		"poses": poses,
	}


# needed_accessors + decode_accessor + build.
static func read(gltf: Dictionary, bin) -> Dictionary:
	var need: Dictionary = needed_accessors(gltf)
	if need.has("error"):
		return need
	var decoded: Dictionary = {}
	for a in need["accessors"]:
		decoded[a] = decode_accessor(gltf, bin, int(a))
	return build(gltf, decoded)
