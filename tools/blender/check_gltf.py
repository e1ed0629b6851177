# tools/blender/check_gltf.py: what Blender's own glTF importer makes of a file.
#
#   blender -b --factory-startup --python tools/blender/check_gltf.py -- FILE.glb OUT.json \
#       [--fps N] [--times T1,T2,...]
#
# Imports FILE with bpy.ops.import_scene.gltf, as a user's File > Import would,
# finds the armature and writes OUT.json with its bone count and names (in the
# armature's order), the first action's frame range, the scene's frame rate
# and, at each time Tk in seconds (default 0), the world position of every
# bone's head (armature.matrix_world @ pose_bone.head) and the rotation part
# of its deform matrix (rest to pose, row-major), and every mesh vertex as
# the armature deforms it (world space, in Blender's order). Blender's importer
# turns glTF's +Y up into Blender's +Z up, (x, y, z) -> (x, -z, y); the heads
# are written as Blender has them, and "axes" says so, so that the caller
# converts its own positions rather than trusting this script to undo what it
# is meant to check. A time maps to Blender frame start + T * fps, evaluated
# with a subframe so times between whole frames work too. Exit 0 when the file
# imported and an armature was found, 1 otherwise (the reason on stderr).
#
# glTF keys are in seconds and carry no frame rate: Blender's importer turns
# them into frames at the scene's rate (24 in the factory settings). --fps N
# sets the scene's rate before the import, as a user sets Output Properties >
# Frame Rate to the clip's rate first, so that keys land on whole frames.
import json
import sys

import bpy
import numpy

# Debian 12 pairs Blender 3.4 with NumPy 1.24, which removed the alias
# numpy.bool; the 3.4 importer still uses it under its default shading
# ("NORMALS") on any mesh with normals, and fails. Restoring the alias (it
# was the builtin bool) keeps every import setting at its default; a user of
# that Blender picks Shading "Smooth" or "Flat" in the import dialogue instead.
if not hasattr(numpy, "bool"):
    numpy.bool = bool


def fail(message):
    sys.stderr.write("check_gltf.py: " + message + "\n")
    sys.exit(1)


def main():
    usage = "usage: blender -b --factory-startup --python check_gltf.py -- FILE.glb OUT.json [--fps N] [--times T1,T2,...]"
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    files, fps_arg, times = [], None, [0.0]
    i = 0
    while i < len(argv):
        if argv[i] in ("--fps", "--times"):
            if i + 1 >= len(argv):
                fail(usage)
            try:
                if argv[i] == "--fps":
                    fps_arg = int(argv[i + 1])
                else:
                    times = [float(t) for t in argv[i + 1].split(",")]
            except ValueError:
                fail(argv[i] + " takes " + ("a whole number of frames per second" if argv[i] == "--fps"
                                            else "seconds separated by commas") + ", not '" + argv[i + 1] + "'")
            i += 2
        else:
            files.append(argv[i])
            i += 1
    if len(files) != 2 or (fps_arg is not None and fps_arg <= 0):
        fail(usage)
    path, out_path = files

    # The factory scene holds a cube, a camera and a light; clear them so the
    # only objects are the file's.
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    if fps_arg is not None:
        bpy.context.scene.render.fps = fps_arg
        bpy.context.scene.render.fps_base = 1.0
    try:
        result = bpy.ops.import_scene.gltf(filepath=path)
    except RuntimeError as e:
        fail(path + ": Blender's glTF importer failed: " + str(e))
    if "FINISHED" not in result:
        fail(path + ": Blender's glTF importer did not finish: " + str(result))

    scene = bpy.context.scene
    armatures = [o for o in scene.objects if o.type == "ARMATURE"]
    if len(armatures) != 1:
        fail(path + ": expected one armature, Blender made " + str(len(armatures)))
    arm = armatures[0]
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        fail(path + ": the armature has no action")

    fps = scene.render.fps / scene.render.fps_base
    start, end = (float(v) for v in action.frame_range)
    names = [b.name for b in arm.data.bones]
    samples = []
    for t in times:
        frame = start + t * fps
        whole = int(frame // 1)
        scene.frame_set(whole, subframe=frame - whole)
        heads, deforms = [], []
        for name in names:
            pbone = arm.pose.bones[name]
            p = arm.matrix_world @ pbone.head
            heads.append([p.x, p.y, p.z])
            # The matrix that carries a vertex bound to this bone from the
            # rest pose to this frame, in world space: what skinning applies,
            # whatever rest orientation (roll) the importer gave the bone.
            d = arm.matrix_world @ pbone.matrix @ pbone.bone.matrix_local.inverted() @ arm.matrix_world.inverted()
            deforms.append([[d[r][c] for c in range(3)] for r in range(3)])
        # Every vertex of every skinned mesh as Blender deforms it, in world
        # space: the armature modifier's result, which is what a user sees.
        depsgraph = bpy.context.evaluated_depsgraph_get()
        vertices = []
        for obj in scene.objects:
            if obj.type != "MESH":
                continue
            evaluated = obj.evaluated_get(depsgraph)
            mesh = evaluated.to_mesh()
            vertices += [list(evaluated.matrix_world @ v.co) for v in mesh.vertices]
            evaluated.to_mesh_clear()
        samples.append({"time": t, "frame": frame, "heads": heads, "deform_rotations": deforms,
                        "vertices": vertices})

    report = {
        "blender": bpy.app.version_string,
        "armature": arm.name,
        "bones": len(names),
        "bone_names": names,
        "action": action.name,
        "actions": len(bpy.data.actions),
        "frame_range": [start, end],
        "scene_frame_range": [scene.frame_start, scene.frame_end],
        "fps": fps,
        "axes": "blender Z up: (x, y, z) glTF -> (x, -z, y)",
        "samples": samples,
    }
    with open(out_path, "w") as f:
        json.dump(report, f, indent=1)


main()
