# toon25d view tables: from a view rotation and a time to every part's values.
#
# This file is the whole per-frame logic of a toon25d player (docs/file-format.md
# sections 2, 3 and 5): canonical angles from a rotation, the cells of a view
# (limited: the nearest; smooth: the multilinear neighbours), the pose blend over
# time, and the blend of the tables (translation, morph weights and colors
# linearly; the roll on the circle; visibility from the blended alpha).
#
# It needs nothing from the engine: no `extends`, no engine classes, only floats,
# ints, Arrays and Dictionaries, and only built-in functions that Godot 3 and
# Godot 4 share under the same names. It parses and runs in both; the Godot 3
# tests run it in the engine against the Python reference. Angles are degrees.
# Godot 3's clamp(), min() and max() return 32-bit floats, so clamp_double() below
# stands in for them: everything here is computed in double precision.
#
# The tables (a Dictionary) come from gltf_tables.gd:
#   axes: [yaw, pitch, roll], each {"start", "step", "count", "wrap"}: cell i at
#     start + i * step; a refined axis also has "values" (cell i at values[i]) and
#     "coarse" (coarse[m]: the index of the coarse node start + m * step). Limited
#     mode snaps to the coarse nodes only; smooth mode blends between any two values.
#   roll_baked: bool; cell_count: int; hidden_alpha: float
#   part_count: int; target_counts: Array of int
#   pose_times: Array; loop: bool; duration: float
#   poses: Array of {"translation": [P arrays of 3*(cells+1)],
#                    "roll": [P arrays of cells+1, radians],
#                    "weights": [P arrays of T_i*(cells+1)],
#                    "colors": array of 4*cells*P (sRGB, straight alpha)}
# The arrays may be Arrays or packed float arrays.

const DEG2RAD = PI / 180.0
const RAD2DEG = 180.0 / PI
# |R[2][1]| this close to 1 is gimbal lock (pitch +-90): roll is folded into yaw.
const GIMBAL = 1e-9


# x clamped into [lo, hi] (in double precision, unlike Godot 3's clamp).
static func clamp_double(x: float, lo: float, hi: float) -> float:
	if x < lo:
		return lo
	if x > hi:
		return hi
	return x


# Rotation matrix (rows) R = Rz(roll) @ Rx(pitch) @ Ry(yaw), degrees.
static func euler_to_matrix(yaw: float, pitch: float, roll: float) -> Array:
	var y: float = yaw * DEG2RAD
	var p: float = pitch * DEG2RAD
	var r: float = roll * DEG2RAD
	var cy: float = cos(y)
	var sy: float = sin(y)
	var cp: float = cos(p)
	var sp: float = sin(p)
	var cr: float = cos(r)
	var sr: float = sin(r)
	return [
		[cr * cy - sr * sp * sy, -sr * cp, cr * sy + sr * sp * cy],
		[sr * cy + cr * sp * sy, cr * cp, sr * sy - cr * sp * cy],
		[-cp * sy, sp, cp * cy],
	]


# Canonical [yaw, pitch, roll] (degrees) of a rotation given as rows:
# yaw and roll in (-180, 180], pitch in [-90, 90].
static func matrix_to_angles(m: Array) -> Array:
	var s: float = clamp_double(float(m[2][1]), -1.0, 1.0)
	var pitch: float = asin(s) * RAD2DEG
	if abs(abs(s) - 1.0) < GIMBAL:
		return [atan2(float(m[0][2]), float(m[0][0])) * RAD2DEG, pitch, 0.0]
	var yaw: float = atan2(-float(m[2][0]), float(m[2][2])) * RAD2DEG
	var roll: float = atan2(-float(m[0][1]), float(m[1][1])) * RAD2DEG
	return [yaw, pitch, roll]


# Any yaw, pitch, roll brought to the canonical angles of the same rotation.
static func canonical_angles(yaw: float, pitch: float, roll: float) -> Array:
	return matrix_to_angles(euler_to_matrix(yaw, pitch, roll))


# The rotation from character to camera coordinates, as rows, from the two
# orthonormal bases given as their axis columns [[x], [y], [z]] in world space:
# R = C^T M, so R[i][j] = camera axis i . character axis j.
static func relative_rotation(camera_axes: Array, character_axes: Array) -> Array:
	var rows: Array = []
	for i in range(3):
		var c: Array = camera_axes[i]
		var row: Array = []
		for j in range(3):
			var a: Array = character_axes[j]
			row.append(
				float(c[0]) * float(a[0]) + float(c[1]) * float(a[1]) + float(c[2]) * float(a[2])
			)
		rows.append(row)
	return rows


# The angle of cell i of an axis (degrees).
static func axis_value(axis: Dictionary, i: int) -> float:
	if axis.has("values"):
		return float(axis["values"][i])
	return float(axis["start"]) + i * float(axis["step"])


# Limited mode on one axis: the nearest cell (ties go up: floor(f + 0.5)); on a
# refined axis the nearest coarse node's cell.
static func axis_nearest(axis: Dictionary, angle: float) -> int:
	var n: int = int(axis["count"])
	var i: int = int(floor((angle - float(axis["start"])) / float(axis["step"]) + 0.5))
	if axis.has("coarse"):
		var coarse: Array = axis["coarse"]
		var m: int = coarse.size()
		if axis["wrap"]:
			return int(coarse[posmod(i, m)])
		if i < 0:
			return int(coarse[0])
		if i > m - 1:
			return int(coarse[m - 1])
		return int(coarse[i])
	if axis["wrap"]:
		return posmod(i, n)
	if i < 0:
		return 0
	if i > n - 1:
		return n - 1
	return i


# The last index i with values[i] <= x (ascending values, values[0] <= x).
static func _last_at_or_below(values: Array, x: float) -> int:
	var lo: int = 0
	var hi: int = values.size()
	while lo < hi:
		var mid: int = (lo + hi) >> 1
		if x < float(values[mid]):
			hi = mid
		else:
			lo = mid + 1
	return lo - 1


# axis_neighbours on a refined axis: linear between the two values around the
# angle; on a wrapping axis the last value's interval ends at start + 360 (cell 0).
static func _refined_neighbours(axis: Dictionary, angle: float) -> Array:
	var values: Array = axis["values"]
	var n: int = int(axis["count"])
	var start: float = float(axis["start"])
	var i0: int = 0
	var v0: float = 0.0
	var t: float = 0.0
	if axis["wrap"]:
		var a: float = start + fposmod(angle - start, 360.0)
		i0 = _last_at_or_below(values, a)
		v0 = float(values[i0])
		var v1: float = start + 360.0
		if i0 + 1 < n:
			v1 = float(values[i0 + 1])
		t = (a - v0) / (v1 - v0)
		return [[i0, 1.0 - t], [(i0 + 1) % n, t]]
	if angle <= float(values[0]):
		return [[0, 1.0], [0, 0.0]]
	if angle >= float(values[n - 1]):
		return [[n - 1, 1.0], [n - 1, 0.0]]
	i0 = _last_at_or_below(values, angle)
	v0 = float(values[i0])
	t = (angle - v0) / (float(values[i0 + 1]) - v0)
	return [[i0, 1.0 - t], [i0 + 1, t]]


# Smooth mode on one axis: [[i0, 1 - t], [i1, t]].
static func axis_neighbours(axis: Dictionary, angle: float) -> Array:
	if axis.has("values"):
		return _refined_neighbours(axis, angle)
	var n: int = int(axis["count"])
	var f: float = (angle - float(axis["start"])) / float(axis["step"])
	var i0: int = int(floor(f))
	var t: float = f - float(i0)
	if axis["wrap"]:
		return [[posmod(i0, n), 1.0 - t], [posmod(i0 + 1, n), t]]
	if i0 < 0:
		return [[0, 1.0], [0, 0.0]]
	if i0 >= n - 1:
		return [[n - 1, 1.0], [n - 1, 0.0]]
	return [[i0, 1.0 - t], [i0 + 1, t]]


# Cell index k = (i_yaw * n_pitch + i_pitch) * n_roll + i_roll.
static func cell_index(tables: Dictionary, i_yaw: int, i_pitch: int, i_roll: int) -> int:
	var axes: Array = tables["axes"]
	return (i_yaw * int(axes[1]["count"]) + i_pitch) * int(axes[2]["count"]) + i_roll


# The cells of a view and their weights: [[k, w], ...] (1 cell limited; 4 or 8 smooth).
# The angles are canonical; with an in-plane roll (not baked) the roll is ignored here.
static func view_cells(
	tables: Dictionary, yaw: float, pitch: float, roll: float, smooth: bool
) -> Array:
	var axes: Array = tables["axes"]
	var baked: bool = tables["roll_baked"]
	if not smooth:
		var ir: int = 0
		if baked:
			ir = axis_nearest(axes[2], roll)
		return [
			[cell_index(tables, axis_nearest(axes[0], yaw), axis_nearest(axes[1], pitch), ir), 1.0]
		]
	var rolls: Array = [[0, 1.0]]
	if baked:
		rolls = axis_neighbours(axes[2], roll)
	var out: Array = []
	for y in axis_neighbours(axes[0], yaw):
		for p in axis_neighbours(axes[1], pitch):
			for r in rolls:
				var w: float = float(y[1]) * float(p[1]) * float(r[1])
				out.append([cell_index(tables, int(y[0]), int(p[0]), int(r[0])), w])
	return out


# The poses around time t and their weights: [[pose, u], ...] (file-format.md 5).
static func pose_shares(times: Array, loop: bool, duration: float, t: float) -> Array:
	var n: int = times.size()
	if n <= 1:
		return [[0, 1.0]]
	var first: float = float(times[0])
	var last: float = float(times[n - 1])
	if loop and duration > 0.0:
		t = first + fposmod(t - first, duration)
		if t >= last:
			var gap: float = first + duration - last
			var u: float = 0.0
			if gap > 0.0:
				u = (t - last) / gap
			return [[n - 1, 1.0 - u], [0, u]]
	if t <= first:
		return [[0, 1.0]]
	if t >= last:
		return [[n - 1, 1.0]]
	var p: int = 0
	while p + 1 < n and float(times[p + 1]) <= t:
		p += 1
	var v: float = (t - float(times[p])) / (float(times[p + 1]) - float(times[p]))
	return [[p, 1.0 - v], [p + 1, v]]


# sRGB to linear on one channel (alpha is not converted).
static func srgb_to_linear(c: float) -> float:
	c = clamp_double(c, 0.0, 1.0)
	if c <= 0.04045:
		return c / 12.92
	return pow((c + 0.055) / 1.055, 2.4)


# Everything a frame needs, from any yaw, pitch, roll (brought to canonical
# angles first), a pose time and a mode (smooth or limited).
static func evaluate(
	tables: Dictionary, yaw: float, pitch: float, roll: float, time: float, smooth: bool
) -> Dictionary:
	var a: Array = canonical_angles(yaw, pitch, roll)
	return evaluate_canonical(tables, float(a[0]), float(a[1]), float(a[2]), time, smooth)


# evaluate() from a rotation matrix (rows, character to camera).
static func evaluate_matrix(tables: Dictionary, m: Array, time: float, smooth: bool) -> Dictionary:
	var a: Array = matrix_to_angles(m)
	return evaluate_canonical(tables, float(a[0]), float(a[1]), float(a[2]), time, smooth)


# evaluate() from canonical angles (matrix_to_angles'), a pose time and a mode.
# Returns a Dictionary (game code may edit it before it is applied):
#   yaw, pitch, roll: the canonical angles used; root_roll: the in-plane roll of
#   the root (degrees; 0 when the roll is baked; snapped in limited mode);
#   cells, poses: what was blended;
#   translation: P arrays [x, y, z]; roll_deg: P floats; visible: P bools;
#   weights: P arrays; color: P arrays (sRGB RGBA); color_linear: P arrays.
static func evaluate_canonical(
	tables: Dictionary, yaw: float, pitch: float, roll: float, time: float, smooth: bool
) -> Dictionary:
	var baked: bool = tables["roll_baked"]
	var root_roll: float = 0.0
	var cell_roll: float = roll
	if not baked:
		# In-plane roll: the root turns; in limited mode the roll snaps to the grid's
		# step like the other angles (the paper's limited-style camera: every angle snapped to the grid).
		root_roll = roll
		cell_roll = 0.0
		if not smooth:
			var step: float = float(tables["axes"][2]["step"])
			root_roll = floor(roll / step + 0.5) * step
	var cells: Array = view_cells(tables, yaw, pitch, cell_roll, smooth)
	var shares: Array = pose_shares(
		tables["pose_times"], tables["loop"], float(tables["duration"]), time
	)
	var n_parts: int = int(tables["part_count"])
	var counts: Array = tables["target_counts"]
	var poses: Array = tables["poses"]
	var hidden: float = float(tables["hidden_alpha"])
	var translation: Array = []
	var roll_deg: Array = []
	var visible: Array = []
	var weights: Array = []
	var color: Array = []
	var color_linear: Array = []
	for i in range(n_parts):
		var n_targets: int = int(counts[i])
		var x: float = 0.0
		var y: float = 0.0
		var z: float = 0.0
		var rc: float = 0.0
		var rs: float = 0.0
		var c: Array = [0.0, 0.0, 0.0, 0.0]
		var w: Array = []
		w.resize(n_targets)
		for t in range(n_targets):
			w[t] = 0.0
		for share in shares:
			var pose: Dictionary = poses[int(share[0])]
			var tr = pose["translation"][i]
			var ro = pose["roll"][i]
			var we = pose["weights"][i]
			var co = pose["colors"]
			for cell in cells:
				var k: int = int(cell[0])
				var a: float = float(share[1]) * float(cell[1])
				if a == 0.0:
					continue
				x += a * tr[3 * k]
				y += a * tr[3 * k + 1]
				z += a * tr[3 * k + 2]
				rc += a * cos(ro[k])
				rs += a * sin(ro[k])
				var base: int = n_targets * k
				for t in range(n_targets):
					w[t] += a * we[base + t]
				var cb: int = 4 * (k * n_parts + i)
				for ch in range(4):
					c[ch] += a * co[cb + ch]
		translation.append([x, y, z])
		roll_deg.append(atan2(rs, rc) * RAD2DEG)
		visible.append(c[3] > hidden)
		weights.append(w)
		color.append(c)
		color_linear.append(
			[srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]), c[3]]
		)
	return {
		"yaw": yaw,
		"pitch": pitch,
		"roll": roll,
		"root_roll": root_roll,
		"cells": cells,
		"poses": shares,
		"translation": translation,
		"roll_deg": roll_deg,
		"visible": visible,
		"weights": weights,
		"color": color,
		"color_linear": color_linear,
	}
