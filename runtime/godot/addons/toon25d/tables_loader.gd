# toon25d tables in Godot 4: gltf_tables.gd with a fast accessor decoder (Toon25DData
# reads a file through it), and the metadata key the import extension stores the data
# under on the model root node.
#
# Godot 4 only (PackedByteArray.slice / to_float32_array); the shared logic it wraps is
# gltf_tables.gd.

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
		decoded[a] = decode(gltf, bin, int(a))
	return GltfTables.build(gltf, decoded)


# A float accessor that is tightly packed is one slice of the buffer; anything
# else goes through the generic (StreamPeerBuffer) decoder.
static func decode(gltf: Dictionary, bin: PackedByteArray, index: int):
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
