# Godot 3 engine check for the toon25d addon (run by tests/test_godot_engine.py).
#
#   TOON25D_JOB=/abs/job.json godot3-server --path PROJECT -s res://engine_check.gd
#
# The job (JSON, written by the test) lists imported .glb files and, for each,
# the cells to sample and the views to evaluate. For each file this script:
#   1. reads the file's bytes and builds the tables with gltf_tables.gd, and
#      reports their values at the sampled cells;
#   2. instances the imported scene, seeks every pose's animation to the middle
#      of each sampled cell and reports every part node's transform and blend
#      shape values, and every part material's albedo color;
#   3. evaluates every view with view_table.gd, applies it to the imported nodes
#      with view_apply.gd and reports both what was computed and what the nodes
#      hold afterwards;
#   4. runs the angle, rotation and pose-time helpers on the job's inputs;
#   5. reads the job's grid axes with gltf_tables.gd and looks angles up on them
#      with view_table.gd (cell angles, limited and smooth mode).
# It writes one JSON report; floats are written exactly, as "#d:" + the hex of
# the double (Godot 3's JSON.print keeps only 6 decimals). Nothing is compared
# here: the Python test compares the report against its own reading of the file.

extends SceneTree

const ViewTable = preload("res://addons/toon25d/view_table.gd")
const GltfTables = preload("res://addons/toon25d/gltf_tables.gd")
const ViewApply = preload("res://addons/toon25d/view_apply.gd")


func _init():
	var job: Dictionary = _read_json(OS.get_environment("TOON25D_JOB"))
	var report: Dictionary = {"engine": Engine.get_version_info(), "files": []}
	for f in job["files"]:
		report["files"].append(_check_file(f))
	report["functions"] = _check_functions(job.get("functions", {}))
	report["bases"] = _check_bases(job.get("bases", []))
	report["axes"] = _check_axes(job.get("axes", []))
	var out := File.new()
	out.open(job["out"], File.WRITE)
	out.store_string(JSON.print(_enc(report)))
	out.close()
	quit()


func _read_json(path: String):
	var f := File.new()
	if f.open(path, File.READ) != OK:
		push_error("cannot open " + path)
		return null
	var text: String = f.get_as_text()
	f.close()
	return JSON.parse(text).result


# Floats as exact hex doubles; everything else as is.
func _enc(v):
	match typeof(v):
		TYPE_REAL:
			return "#d:" + var2bytes(v).hex_encode()
		TYPE_ARRAY, TYPE_REAL_ARRAY, TYPE_INT_ARRAY:
			var out: Array = []
			for x in v:
				out.append(_enc(x))
			return out
		TYPE_DICTIONARY:
			var d: Dictionary = {}
			for k in v:
				d[str(k)] = _enc(v[k])
			return d
		TYPE_VECTOR3:
			return _enc([v.x, v.y, v.z])
		TYPE_QUAT:
			return _enc([v.x, v.y, v.z, v.w])
		TYPE_COLOR:
			return _enc([v.r, v.g, v.b, v.a])
	return v


func _check_file(f: Dictionary) -> Dictionary:
	var result: Dictionary = {"name": f["name"]}
	var file := File.new()
	if file.open(f["path"], File.READ) != OK:
		result["error"] = "cannot open " + str(f["path"])
		return result
	var bytes = file.get_buffer(file.get_len())
	file.close()
	var glb: Dictionary = GltfTables.split_glb(bytes)
	if glb.has("error"):
		result["error"] = glb["error"]
		return result
	var gltf: Dictionary = JSON.parse(glb["json_text"]).result
	var tables: Dictionary = GltfTables.read(gltf, glb["bin"])
	if tables.has("error"):
		result["error"] = tables["error"]
		return result
	var cells: Array = f["cells"]
	result["tables"] = _table_summary(tables, cells)

	var scene = load(f["res"]).instance()
	get_root().add_child(scene)
	var model_root = _find_model_root(scene, tables["part_names"])
	if model_root == null:
		result["error"] = "no node has every part as a child"
		return result
	result["model_root"] = str(scene.get_path_to(model_root))
	result["scene"] = _scene_values(scene, model_root, tables, gltf, cells)

	var binding: Dictionary = ViewApply.bind(model_root, tables, true)
	if binding.has("error"):
		result["error"] = binding["error"]
		return result
	var views: Array = []
	for v in f["views"]:
		var view: Dictionary
		if v.has("matrix"):
			view = ViewTable.evaluate_matrix(tables, v["matrix"], float(v["time"]), bool(v["smooth"]))
		else:
			var a: Array = v["angles"]
			view = ViewTable.evaluate(
				tables, float(a[0]), float(a[1]), float(a[2]), float(v["time"]), bool(v["smooth"])
			)
		ViewApply.apply(binding, view, true)
		views.append({"view": view, "applied": _node_values(binding, tables)})
	result["views"] = views
	result["timing"] = _timing(tables, binding, int(f.get("timing_runs", 200)))
	scene.queue_free()
	return result


# Microseconds per evaluate (smooth and limited) and per apply, averaged over runs.
func _timing(tables: Dictionary, binding: Dictionary, runs: int) -> Dictionary:
	var out: Dictionary = {"runs": runs}
	for smooth in [true, false]:
		var t0: int = OS.get_ticks_usec()
		for n in range(runs):
			ViewTable.evaluate(tables, 37.0 + n, 12.5, 3.0, 0.01 * n, smooth)
		out["evaluate_smooth_us" if smooth else "evaluate_limited_us"] = float(OS.get_ticks_usec() - t0) / runs
	var view: Dictionary = ViewTable.evaluate(tables, 37.0, 12.5, 3.0, 0.0, true)
	var t1: int = OS.get_ticks_usec()
	for n in range(runs):
		ViewApply.apply(binding, view, true)
	out["apply_us"] = float(OS.get_ticks_usec() - t1) / runs
	return out


func _table_summary(tables: Dictionary, cells: Array) -> Dictionary:
	var out: Dictionary = {}
	for key in ["part_names", "target_counts", "cell_count", "roll_baked", "pose_times", "loop", "duration", "hidden_alpha"]:
		out[key] = tables[key]
	var n_parts: int = int(tables["part_count"])
	var poses: Array = []
	for pose in tables["poses"]:
		var per_cell: Array = []
		for kf in cells:
			var k: int = int(kf)
			var parts: Array = []
			for i in range(n_parts):
				var n_targets: int = int(tables["target_counts"][i])
				var tr = pose["translation"][i]
				var w: Array = []
				for t in range(n_targets):
					w.append(pose["weights"][i][n_targets * k + t])
				var c: Array = []
				for ch in range(4):
					c.append(pose["colors"][4 * (k * n_parts + i) + ch])
				parts.append({
					"translation": [tr[3 * k], tr[3 * k + 1], tr[3 * k + 2]],
					"roll": pose["roll"][i][k], "weights": w, "color": c,
				})
			per_cell.append(parts)
		poses.append(per_cell)
	out["poses"] = poses
	return out


func _find_model_root(node, names: Array):
	var all: bool = names.size() > 0
	for n in names:
		if not node.has_node(NodePath(str(n))):
			all = false
			break
	if all:
		return node
	for c in node.get_children():
		var found = _find_model_root(c, names)
		if found != null:
			return found
	return null


func _find_player(node):
	if node is AnimationPlayer:
		return node
	for c in node.get_children():
		var found = _find_player(c)
		if found != null:
			return found
	return null


# The imported scene at the middle of each sampled cell, every pose.
func _scene_values(scene, model_root, tables: Dictionary, gltf: Dictionary, cells: Array) -> Dictionary:
	var out: Dictionary = {}
	var names: Array = tables["part_names"]
	var shapes: Array = []
	var albedo: Array = []
	for i in range(names.size()):
		var node = model_root.get_node(NodePath(str(names[i])))
		var s: Array = []
		if node.mesh != null:
			for t in range(node.mesh.get_blend_shape_count()):
				s.append(node.mesh.get_blend_shape_name(t))
			var m = node.mesh.surface_get_material(0)
			albedo.append(m.albedo_color if m != null else null)
		else:
			albedo.append(null)
		shapes.append(s)
	out["blend_shapes"] = shapes
	out["albedo"] = albedo
	var player = _find_player(scene)
	out["animations"] = player.get_animation_list() if player != null else []
	var ext: Dictionary = GltfTables.extension_of(gltf)
	var poses: Array = []
	for pose in ext["poses"]:
		var anim_name: String = str(gltf["animations"][int(pose["animation"])].get("name", ""))
		var per_cell: Array = []
		if player != null and not player.has_animation(anim_name):
			# Godot drops the characters node names cannot hold (": . @ / \" %") from
			# animation names: "view_grid:walk" is imported as "view_gridwalk".
			for bad in [":", ".", "@", "/", "\"", "%"]:
				anim_name = anim_name.replace(bad, "")
		if player == null or not player.has_animation(anim_name):
			poses.append({"animation": anim_name, "missing": true})
			continue
		player.play(anim_name)
		var length: float = player.get_animation(anim_name).length
		for kf in cells:
			player.seek((float(kf) + 0.5) * float(tables["cell_duration"]), true)
			var parts: Array = []
			for i in range(names.size()):
				var node = model_root.get_node(NodePath(str(names[i])))
				var xf: Transform = node.transform
				var w: Array = []
				for s in shapes[i]:
					w.append(node.get("blend_shapes/" + s))
				parts.append({
					"origin": xf.origin,
					"quat": Quat(xf.basis.orthonormalized()) if xf.basis.determinant() > 1e-12 else Quat(),
					"scale": xf.basis.get_scale(),
					"weights": w,
				})
			per_cell.append(parts)
		player.stop()
		poses.append({"animation": anim_name, "length": length, "cells": per_cell})
	out["poses"] = poses
	return out


# What the part nodes hold after ViewApply.apply.
func _node_values(binding: Dictionary, tables: Dictionary) -> Dictionary:
	var parts: Array = []
	for i in range(binding["parts"].size()):
		var node = binding["parts"][i]
		var xf: Transform = node.transform
		var w: Array = []
		for p in binding["shapes"][i]:
			w.append(node.get(p))
		var m = binding["materials"][i]
		parts.append({
			"origin": xf.origin,
			"roll": atan2(xf.basis.x.y, xf.basis.x.x),
			"scale": xf.basis.get_scale(),
			"visible": node.visible,
			"weights": w,
			"albedo": m.albedo_color if m != null else null,
			"override": node.material_override == m,
		})
	var rb: Basis = binding["root"].transform.basis
	return {"parts": parts, "root_roll": atan2(rb.x.y, rb.x.x)}


func _check_functions(fn: Dictionary) -> Dictionary:
	var out: Dictionary = {}
	var angles: Array = []
	for m in fn.get("matrices", []):
		angles.append(ViewTable.matrix_to_angles(m))
	out["matrix_to_angles"] = angles
	var mats: Array = []
	for a in fn.get("euler", []):
		mats.append(ViewTable.euler_to_matrix(float(a[0]), float(a[1]), float(a[2])))
	out["euler_to_matrix"] = mats
	var rel: Array = []
	for pair in fn.get("relative", []):
		rel.append(ViewTable.relative_rotation(pair[0], pair[1]))
	out["relative_rotation"] = rel
	var shares: Array = []
	for q in fn.get("pose_shares", []):
		shares.append(ViewTable.pose_shares(q["times"], bool(q["loop"]), float(q["duration"]), float(q["t"])))
	out["pose_shares"] = shares
	var lin: Array = []
	for c in fn.get("srgb", []):
		lin.append(ViewTable.srgb_to_linear(float(c)))
	out["srgb_to_linear"] = lin
	return out


# Each case's axis as gltf_tables.gd reads it (or its error), its cells' angles, and
# view_table.gd's limited (nearest) and smooth (neighbours) lookups of the case's angles.
func _check_axes(cases: Array) -> Array:
	var out: Array = []
	for case in cases:
		var axis: Dictionary = GltfTables.axis_of(case["axis"])
		if axis.has("error"):
			out.append({"error": axis["error"]})
			continue
		var values: Array = []
		for i in range(int(axis["count"])):
			values.append(ViewTable.axis_value(axis, i))
		var nearest: Array = []
		var neighbours: Array = []
		for a in case["angles"]:
			nearest.append(ViewTable.axis_nearest(axis, float(a)))
			neighbours.append(ViewTable.axis_neighbours(axis, float(a)))
		out.append({"values": values, "nearest": nearest, "neighbours": neighbours})
	return out


# The view rotation from real engine nodes, as the Godot 4 node computes it: a Camera
# placed with look_at_from_position and a Spatial turned about an axis; the axes are
# the global bases' columns (Basis.x, .y, .z), the same in Godot 3 and 4.
func _check_bases(cases: Array) -> Array:
	var out: Array = []
	for c in cases:
		var character := Spatial.new()
		var camera := Camera.new()
		get_root().add_child(character)
		get_root().add_child(camera)
		var ax: Array = c["axis"]
		character.transform = Transform(
			Basis(Vector3(ax[0], ax[1], ax[2]).normalized(), float(c["angle"]) * PI / 180.0),
			Vector3(c["origin"][0], c["origin"][1], c["origin"][2])
		)
		var eye: Array = c["eye"]
		var up: Array = c["up"]
		camera.look_at_from_position(
			Vector3(eye[0], eye[1], eye[2]), character.global_transform.origin, Vector3(up[0], up[1], up[2])
		)
		var rows: Array = ViewTable.relative_rotation(
			_axes(camera.global_transform.basis.orthonormalized()),
			_axes(character.global_transform.basis.orthonormalized())
		)
		out.append({"rows": rows, "angles": ViewTable.matrix_to_angles(rows)})
		character.queue_free()
		camera.queue_free()
	return out


func _axes(b: Basis) -> Array:
	return [[b.x.x, b.x.y, b.x.z], [b.y.x, b.y.y, b.y.z], [b.z.x, b.z.y, b.z.z]]
