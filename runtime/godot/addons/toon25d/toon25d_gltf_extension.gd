@tool
extends GLTFDocumentExtension
## Reads a toon25d .glb's data (the TOON25D_view_grid tables and the part meshes,
## a Toon25DData) when it is imported and stores it on the imported model root node
## (metadata "toon25d_view_grid"), where a Toon25DCharacter finds it. The editor
## plugin (plugin.gd) registers it; a game may too, to import files at run time.
##
## The tables come from the file's own accessors (animation samplers, color table),
## so they are exact whatever the animation import settings are. Files without
## the extension are skipped.

const TablesLoader = preload("tables_loader.gd")
const DataScript = preload("toon25d_data.gd")
const EXTENSION = "TOON25D_view_grid"


func _get_supported_extensions() -> PackedStringArray:
	return PackedStringArray([EXTENSION])


func _import_preflight(_state: GLTFState, extensions: PackedStringArray) -> Error:
	return OK if extensions.has(EXTENSION) else ERR_SKIP


func _import_post(state: GLTFState, _root: Node) -> Error:
	var gltf: Dictionary = state.json
	var bin: PackedByteArray = state.glb_data
	var buffers: Array = state.get_buffers()
	if buffers.size() > 0:
		bin = buffers[0]
	var got: Variant = DataScript.from_gltf(gltf, bin)
	if got is String:
		push_warning("toon25d: %s: %s (no view tables stored)" % [state.scene_name, got])
		return OK
	var data: Toon25DData = got
	var root_index: int = int(gltf["extensions"][EXTENSION]["root"])
	var model_root: Node = state.get_scene_node(root_index)
	if model_root == null:
		push_warning("toon25d: %s: the root node was not imported" % state.scene_name)
		return OK
	var ext_parts: Array = gltf["extensions"][EXTENSION]["parts"]
	var gltf_nodes: Array = gltf.get("nodes", [])
	var paths := PackedStringArray()
	for part in ext_parts:
		# By name: Godot replaces the mesh nodes it made (ImporterMeshInstance3D) before
		# this runs, and the state still lists the freed ones (asking for them logs
		# ObjectDB errors).
		var gltf_name: String = str(gltf_nodes[int(part["node"])].get("name", ""))
		var node: Node = model_root.find_child(gltf_name.validate_node_name(), true, false)
		paths.append(_path_below(model_root, node))
	data.part_paths = paths
	model_root.set_meta(TablesLoader.META, data)
	return OK


# The path of node below root, from the nodes' names (the scene is not in a tree yet,
# so Node.get_path_to() does not apply); the node's own name if it is not below root.
static func _path_below(root: Node, node: Node) -> String:
	if node == null:
		return ""
	var names: Array = []
	var n: Node = node
	while n != null and n != root:
		names.push_front(str(n.name))
		n = n.get_parent()
	if n == null:
		return str(node.name)
	return "/".join(names)
