@tool
extends GLTFDocumentExtension
## Reads the TOON25D_view_grid tables when a toon25d .glb is imported and stores
## them on the imported model root node (metadata "toon25d_view_grid"), where a
## Toon25DCharacter finds them. The editor plugin (plugin.gd) registers it.
##
## The tables come from the file's own accessors (animation samplers, color table),
## so they are exact whatever the animation import settings are. Files without
## the extension are skipped.

const TablesLoader = preload("tables_loader.gd")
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
	var tables: Dictionary = TablesLoader.read(gltf, bin)
	if tables.has("error"):
		push_warning(
			"toon25d: %s: %s (no view tables stored)" % [state.scene_name, tables["error"]]
		)
		return OK
	var model_root: Node = state.get_scene_node(int(tables["root"]))
	if model_root == null:
		push_warning("toon25d: %s: the root node was not imported" % state.scene_name)
		return OK
	var paths: Array = []
	for n in tables["part_nodes"]:
		var node: Node = state.get_scene_node(int(n))
		paths.append(str(model_root.get_path_to(node)) if node != null else "")
	tables["part_paths"] = paths
	model_root.set_meta(TablesLoader.META, TablesLoader.packed(tables))
	return OK
