extends Node3D
# Godot 4.6 check (tests/test_godot4_engine.py): the "simplest player", Godot's own import of a
# toon25d file (GLTFDocument at run time, animations on) with its AnimationPlayer sought to the
# middle of cells: what the part nodes hold (translation, rotation, scale, blend shapes, material
# color), to compare with the file's tables. No addon code plays here; the extension is
# registered only so that the part paths are known.
#
# Job (res://job.json): {"files": [{"name", "res", "animations": [Godot's names, per pose],
# "cell_duration", "cells": [k, ...]}]}. Prints per file, pose and cell
# {"anim_of", "pose", "cell", "parts": [...]}, per file {"animations_of", "names": [...]},
# then "TOON25D_DONE".

const Extension = preload("res://addons/toon25d/toon25d_gltf_extension.gd")
const TablesLoader = preload("res://addons/toon25d/tables_loader.gd")

var _extension: GLTFDocumentExtension


func _ready() -> void:
	_extension = Extension.new()
	GLTFDocument.register_gltf_document_extension(_extension)
	var job: Dictionary = JSON.parse_string(FileAccess.get_file_as_string("res://job.json"))
	for f in job["files"]:
		var doc := GLTFDocument.new()
		var state := GLTFState.new()
		doc.append_from_buffer(FileAccess.get_file_as_bytes(f["res"]), "", state)
		var scene: Node3D = doc.generate_scene(state) as Node3D
		add_child(scene)
		var player: AnimationPlayer = scene.find_children("*", "AnimationPlayer", true, false)[0]
		var root: Node3D = _find_meta(scene)
		var data: Toon25DData = root.get_meta(TablesLoader.META)
		print("TOON25D_JSON ", JSON.stringify({"animations_of": f["name"], "names": player.get_animation_list()}))
		var anims: Array = f["animations"]
		for p in range(anims.size()):
			if not player.has_animation(anims[p]):
				continue
			player.play(anims[p])
			for k in f["cells"]:
				player.seek((float(k) + 0.5) * float(f["cell_duration"]), true)
				var parts: Array = []
				for i in range(data.part_count()):
					parts.append(_read(root.get_node(NodePath(data.part_paths[i]))))
				var line: Dictionary = {"anim_of": f["name"], "pose": p, "cell": k, "parts": parts}
				print("TOON25D_JSON ", JSON.stringify(line, "", false, true))
			player.stop()
		remove_child(scene)
		scene.free()
		await get_tree().process_frame
	print("TOON25D_DONE")


func _read(node: Node3D) -> Dictionary:
	var q: Quaternion = node.quaternion
	var out: Dictionary = {
		"origin": [node.position.x, node.position.y, node.position.z],
		"quat": [q.x, q.y, q.z, q.w],
		"scale": [node.scale.x, node.scale.y, node.scale.z],
	}
	var w: Array = []
	var mi := node as MeshInstance3D
	if mi != null and mi.mesh != null:
		for t in range(mi.mesh.get_blend_shape_count()):
			w.append(mi.get_blend_shape_value(t))
		var m: Material = mi.get_active_material(0)
		if m is BaseMaterial3D:
			var c: Color = (m as BaseMaterial3D).albedo_color
			out["albedo"] = [c.r, c.g, c.b, c.a]
	out["weights"] = w
	return out


func _find_meta(node: Node) -> Node3D:
	if node is Node3D and node.has_meta(TablesLoader.META):
		return node as Node3D
	for c in node.get_children():
		var found: Node3D = _find_meta(c)
		if found != null:
			return found
	return null
