# toon25d tables in Godot 4: gltf_tables.gd with a fast accessor decoder, a .glb
# reader, and the compact (packed) form the import extension stores on the model
# root node as metadata.
#
# Godot 4 only (PackedByteArray.slice / to_float32_array, FileAccess,
# JSON.parse_string); the shared logic it wraps is gltf_tables.gd.

const GltfTables = preload("gltf_tables.gd")

# The metadata key on the imported model root (the node made from the file's root node).
const META = "toon25d_view_grid"


# Tables from a parsed glTF document and the bytes of its buffer 0, or {"error"}.
static func read(gltf: Dictionary, bin: PackedByteArray) -> Dictionary:
	var need: Dictionary = GltfTables.needed_accessors(gltf)
	if need.has("error"):
		return need
	var decoded: Dictionary = {}
	for a in need["accessors"]:
		decoded[a] = _decode(gltf, bin, int(a))
	return GltfTables.build(gltf, decoded)


# Tables from a .glb file (res://, user:// or a file system path), or {"error"}.
static func read_glb_file(path: String) -> Dictionary:
	if not FileAccess.file_exists(path):
		return {"error": "%s: no such file" % path}
	var data: PackedByteArray = FileAccess.get_file_as_bytes(path)
	var glb: Dictionary = GltfTables.split_glb(data)
	if glb.has("error"):
		return {"error": "%s: %s" % [path, glb["error"]]}
	var gltf = JSON.parse_string(glb["json_text"])
	if typeof(gltf) != TYPE_DICTIONARY:
		return {"error": "%s: the JSON chunk does not parse" % path}
	var bin: PackedByteArray = PackedByteArray()
	if glb["bin"] != null:
		bin = glb["bin"]
	var tables: Dictionary = read(gltf, bin)
	if tables.has("error"):
		return {"error": "%s: %s" % [path, tables["error"]]}
	return tables


# The same tables with every float table as a PackedFloat32Array (the file's
# values are float32: nothing is lost but the rolls' last bits): small in a
# saved scene and fast to index.
static func packed(tables: Dictionary) -> Dictionary:
	var out: Dictionary = tables.duplicate()
	var poses: Array = []
	for pose in tables["poses"]:
		var p: Dictionary = pose.duplicate()
		for key in ["translation", "roll", "weights"]:
			var arrays: Array = []
			for a in pose[key]:
				arrays.append(PackedFloat32Array(a))
			p[key] = arrays
		p["colors"] = PackedFloat32Array(pose["colors"])
		poses.append(p)
	out["poses"] = poses
	return out


# A float accessor that is tightly packed is one slice of the buffer; anything
# else goes through the generic (StreamPeerBuffer) decoder.
static func _decode(gltf: Dictionary, bin: PackedByteArray, index: int):
	var accessors: Array = gltf.get("accessors", [])
	if index < 0 or index >= accessors.size():
		return null
	var acc: Dictionary = accessors[index]
	var comps: int = int(GltfTables.COMPONENTS.get(str(acc.get("type", "")), 0))
	if int(acc.get("componentType", 0)) != 5126 or comps == 0 or acc.has("sparse"):
		return GltfTables.decode_accessor(gltf, bin, index)
	if not acc.has("bufferView"):
		return GltfTables.decode_accessor(gltf, bin, index)
	var views: Array = gltf.get("bufferViews", [])
	var vi: int = int(acc["bufferView"])
	if vi < 0 or vi >= views.size():
		return null
	var view: Dictionary = views[vi]
	var stride: int = int(view.get("byteStride", comps * 4))
	if stride != comps * 4 or int(view.get("buffer", 0)) != 0:
		return GltfTables.decode_accessor(gltf, bin, index)
	var start: int = int(view.get("byteOffset", 0)) + int(acc.get("byteOffset", 0))
	var length: int = int(acc.get("count", 0)) * comps * 4
	if start < 0 or start + length > bin.size():
		return null
	return bin.slice(start, start + length).to_float32_array()
