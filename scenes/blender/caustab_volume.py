"""caustab_volume.py -- a caustab table rendered by Blender (Cycles), headless:

  blender -b --factory-startup -P scenes/blender/caustab_volume.py -- \\
      --vdb TABLE.vdb [--floor SLICE.exr] -o OUT.png [options]

The .vdb (caustab build --depths 0:D:K -o TABLE.vdb) is loaded as a Blender
volume. caustab's grid has +z pointing down from the water surface (world
(x, y, z) = (x, y, depth)); Blender's world is z-up, so the object is
mirrored in z (scale (1, 1, -1)): table x, y stay Blender's x, y, and depth
d lies at z = -d under the water level z = 0. A table written with
--vdb-up z is z-up already (its grid maps depth d to z = -d, the deepest
plane at index 0, as its metadata depth_axis says: its translation in z is
negative) and is placed as it is. The grid "density" (the
table's relative intensity, mean 1) drives the volume's emission: sunlight
scattered toward the eye in proportion to the local irradiance, times the
sunlight left at that depth after absorption. Copies of the volume (one
object per tile, sharing the data) fill the scene around the camera.
The floor (--floor, the table's EXR slice at the floor's depth, or the
table's last depth) is a plane lit by that slice: an emission shader
tiled every tile meters. Water absorbs by colour (Pope & Fry 1997) and
scatters a little (a homogeneous volume box).

Options:
  --vdb PATH          the table (a caustab .vdb: grid density, metadata tile, depths)
  --floor PATH        the floor's slice (.exr from caustab); default: none, the floor is dark sand
  -o PATH             output .png (8-bit, Blender's Filmic view) or .exr (linear, float)
  --width W --height H  (default 1280 x 720)
  --samples S         Cycles samples per pixel (default 32)
  --tiles K           K x K copies of the tile around the camera (default 3)
  --tile L            the tile [m] (default: from the grid's bounds, whole OpenVDB leaves)
  --probe MODE        tests: an orthographic view straight down one tile, emission only,
                      no water: "integral" shows the depth integral of the density,
                      "depth" the integral of density x depth [m] (orientation of the depth axis)
Blender 3.4 (Debian 12). Prints one line "caustab_volume: ..." with the grid found.
"""
import math, os, sys

import bpy

WATER_ABSORPTION = (0.266, 0.0557, 0.0101)  # 1/m at 611, 549, 464 nm (Pope & Fry 1997)
SCATTERING = 0.08                           # 1/m, clear water
# Blender puts voxel i's centre at (i + 1/2) x voxel size, half a voxel past OpenVDB's i x voxel size
# (caustab's convention: x = i dx, depth = the table's depths); tests/test_blender.py measures it
BLENDER_VOXEL_CENTRE = 0.5


def parse(argv):
    args = {"vdb": None, "floor": None, "out": None, "width": 1280, "height": 720, "samples": 32, "tiles": 3,
            "probe": None, "tile": None}
    names = {"--vdb": "vdb", "--floor": "floor", "-o": "out", "--width": "width", "--height": "height",
             "--samples": "samples", "--tiles": "tiles", "--probe": "probe", "--tile": "tile"}
    i = 0
    while i < len(argv):
        key = names.get(argv[i])
        if key is None or i + 1 >= len(argv):
            sys.exit("caustab_volume: unexpected '%s' (see the docstring of %s)" % (argv[i], __file__))
        value = argv[i + 1]
        args[key] = int(value) if key in ("width", "height", "samples", "tiles") else \
            float(value) if key == "tile" else value
        i += 2
    if not args["vdb"] or not args["out"]:
        sys.exit("caustab_volume: needs --vdb TABLE.vdb and -o OUT.png")
    if args["probe"] not in (None, "integral", "depth"):
        sys.exit("caustab_volume: --probe %s: accepted: integral, depth" % args["probe"])
    return args


def load_volume(path):
    vol = bpy.data.volumes.new("caustab_table")
    vol.filepath = os.path.abspath(path)
    vol.grids.load()
    names = [g.name for g in vol.grids]
    if "density" not in names:
        sys.exit("caustab_volume: %s: no grid 'density' (grids: %s)" % (path, ", ".join(names) or "none"))
    grid = vol.grids["density"]
    m = grid.matrix_object  # index -> object space: voxel size (dx, dx, dz), translation (0, 0, z of index 0)
    global DEPTH_SIGN, DEPTH_STEP
    dx, dz = m[0][0], m[2][2]
    DEPTH_STEP = dz
    DEPTH_SIGN = -1 if m[2][3] < 0 else 1  # --vdb-up z: index 0 at z = -(deepest depth)
    print("caustab_volume: %s: grid density, %s, voxel %.5g x %.5g x %.5g m, %s" % (
        path, grid.data_type, dx, m[1][1], dz, "z up (--vdb-up z)" if DEPTH_SIGN < 0 else "+z down"))
    return vol, dx, dz


# +1: the grid's object-space z is the depth (caustab's default); -1: it is
# minus the depth (--vdb-up z). Set by load_volume, with the depth step.
DEPTH_SIGN = 1
DEPTH_STEP = 0.0


def table_extent(vol_obj):
    """The volume's bounding box in its own (table) space: x, y, depth."""
    bpy.context.view_layer.update()
    xs, ys, zs = zip(*(tuple(c) for c in vol_obj.bound_box))
    depths = [DEPTH_SIGN * z for z in zs]
    return (min(xs), max(xs)), (min(ys), max(ys)), (min(depths), max(depths))


def volume_object(vol, name, offset=(0, 0)):
    obj = bpy.data.objects.new(name, vol)
    obj.scale = (1, 1, -DEPTH_SIGN)  # depth d at Blender's z = -d: +z down mirrored, a z-up grid as it is
    # Blender samples voxel k half a voxel past OpenVDB's k: moved back, so
    # that each depth plane's values sit at its depth
    obj.location = (offset[0], offset[1], DEPTH_SIGN * BLENDER_VOXEL_CENTRE * DEPTH_STEP)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def node_material(name):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    return mat, nodes, links, out


def emission_volume_material(weight_by_depth, strength, colour):
    """Volume emission = strength x colour x density [x depth]: no absorption."""
    mat, nodes, links, out = node_material("caustab_emission")
    attr = nodes.new("ShaderNodeAttribute")
    attr.attribute_name = "density"
    emit = nodes.new("ShaderNodeEmission")
    emit.inputs["Color"].default_value = (*colour, 1)
    value = attr.outputs["Fac"]
    if weight_by_depth:  # the depth is -z in Blender's world (volume_object places the planes at z = -depth)
        geo = nodes.new("ShaderNodeNewGeometry")
        sep = nodes.new("ShaderNodeSeparateXYZ")
        links.new(geo.outputs["Position"], sep.inputs["Vector"])
        depth = nodes.new("ShaderNodeMath")
        depth.operation = "MULTIPLY"
        depth.inputs[1].default_value = -1.0
        links.new(sep.outputs["Z"], depth.inputs[0])
        mul = nodes.new("ShaderNodeMath")
        mul.operation = "MULTIPLY"
        links.new(value, mul.inputs[0])
        links.new(depth.outputs["Value"], mul.inputs[1])
        value = mul.outputs["Value"]
    scale = nodes.new("ShaderNodeMath")
    scale.operation = "MULTIPLY"
    scale.inputs[1].default_value = strength
    links.new(value, scale.inputs[0])
    links.new(scale.outputs["Value"], emit.inputs["Strength"])
    links.new(emit.outputs["Emission"], out.inputs["Volume"])
    return mat


def water_material(haze):
    """A homogeneous box of water: extinction by colour (absorption, and the
    light scattered out), and the diffuse light scattered in as emission, so
    long paths tend to the radiance haze; no path-traced scattering (fast)."""
    mat, nodes, links, out = node_material("water")
    ext = [a + SCATTERING for a in WATER_ABSORPTION]
    absorb = nodes.new("ShaderNodeVolumeAbsorption")
    # Cycles' absorption coefficient is density x (1 - colour): density 1, colour = 1 - extinction
    absorb.inputs["Color"].default_value = (*(1 - e for e in ext), 1)
    absorb.inputs["Density"].default_value = 1.0
    emit = nodes.new("ShaderNodeEmission")
    emit.inputs["Color"].default_value = (*(e * h for e, h in zip(ext, haze)), 1)
    emit.inputs["Strength"].default_value = 1.0
    add = nodes.new("ShaderNodeAddShader")
    links.new(absorb.outputs[0], add.inputs[0])
    links.new(emit.outputs[0], add.inputs[1])
    links.new(add.outputs[0], out.inputs["Volume"])
    return mat


def floor_material(slice_path, tile, strength):
    mat, nodes, links, out = node_material("floor")
    emit = nodes.new("ShaderNodeEmission")
    emit.inputs["Strength"].default_value = strength
    if slice_path:
        coord = nodes.new("ShaderNodeTexCoord")
        mapping = nodes.new("ShaderNodeMapping")
        mapping.inputs["Scale"].default_value = (1 / tile, -1 / tile, 1)  # image row j = table y: top row first
        links.new(coord.outputs["Object"], mapping.inputs["Vector"])
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = bpy.data.images.load(os.path.abspath(slice_path))
        tex.image.colorspace_settings.name = "Non-Color"  # the table's values, not a picture
        tex.extension = "REPEAT"
        links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
        sand = nodes.new("ShaderNodeMixRGB")
        sand.blend_type = "MULTIPLY"
        sand.inputs["Fac"].default_value = 1.0
        sand.inputs["Color2"].default_value = (0.72, 0.66, 0.50, 1)
        links.new(tex.outputs["Color"], sand.inputs["Color1"])
        links.new(sand.outputs["Color"], emit.inputs["Color"])
    else:
        emit.inputs["Color"].default_value = (0.3, 0.28, 0.2, 1)
    links.new(emit.outputs["Emission"], out.inputs["Surface"])
    return mat


def setup_render(args, probe):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = args["samples"]
    scene.cycles.use_denoising = False  # Debian's Blender 3.4 is built without OpenImageDenoise
    scene.cycles.volume_step_rate = 0.25 if probe else 1.0
    scene.cycles.volume_max_steps = 4096
    scene.cycles.volume_bounces = 0  # emission and absorption only: no scattering to trace
    scene.cycles.max_bounces = 2
    scene.render.resolution_x, scene.render.resolution_y = args["width"], args["height"]
    scene.render.resolution_percentage = 100
    scene.render.filepath = os.path.abspath(args["out"])
    exr = args["out"].lower().endswith(".exr")
    scene.render.image_settings.file_format = "OPEN_EXR" if exr else "PNG"
    if exr:
        scene.render.image_settings.color_depth = "32"
    scene.view_settings.view_transform = "Standard" if probe else "Filmic"
    scene.render.filter_size = 0.01 if probe else 1.5  # the probe: each pixel its own column of voxels
    world = bpy.data.worlds.new("world")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0, 0, 0, 1) if probe else (0.02, 0.12, 0.2, 1)
    bg.inputs["Strength"].default_value = 1.0
    scene.world = world


def probe_scene(args, vol, dx):
    """One tile straight down, orthographic, one pixel per texel column."""
    obj = volume_object(vol, "table")
    obj.data.materials.append(emission_volume_material(args["probe"] == "depth", 1.0, (1, 1, 1)))
    n = args["width"]
    cam_data = bpy.data.cameras.new("probe")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = n * dx
    cam_data.clip_end = 1000
    cam = bpy.data.objects.new("probe", cam_data)
    # pixel i's centre on voxel i's centre; image row 0 (top) at table y = 0
    centre = (n / 2 - 0.5 + BLENDER_VOXEL_CENTRE) * dx
    cam.location = (centre, centre, 10)
    cam.rotation_euler = (0, 0, 0)  # looking down -z, up = +y
    cam.scale = (1, -1, 1)           # flip so that rows grow with table y, as caustab's slices do
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam


def art_scene(args, vol, dx, dz):
    """Under water, looking across and up into the light; copies of the tile around the camera."""
    probe = volume_object(vol, "extent")
    (x0, x1), (y0, y1), (z0, z1) = table_extent(probe)  # rounded out to OpenVDB's 8^3 leaves
    bpy.data.objects.remove(probe)
    tile = args["tile"] or round((x1 - x0) / (8 * dx)) * 8 * dx
    depth = z1
    # copies exactly a tile apart: the cubic B-spline tails of neighbours add up
    # to the interpolation of the periodic grid, so no seam
    emission = emission_volume_material(False, 0.02, (0.75, 0.92, 1.0))
    k = args["tiles"]
    for i in range(k):
        for j in range(k):
            obj = volume_object(vol, "table_%d_%d" % (i, j), ((i - k // 2) * tile, (j - k // 2) * tile))
            if not obj.data.materials:
                obj.data.materials.append(emission)
    half = k * tile / 2
    bpy.ops.mesh.primitive_cube_add(size=1, location=(0, 0, -depth / 2))
    water = bpy.context.active_object
    water.name = "water"
    water.scale = (2 * half, 2 * half, depth)
    water.data.materials.append(water_material((0.004, 0.05, 0.09)))
    bpy.ops.mesh.primitive_plane_add(size=2 * half, location=(0, 0, -depth - 1e-3))
    floor = bpy.context.active_object
    floor.name = "floor"
    floor.data.materials.append(floor_material(args["floor"], tile, 0.35))
    cam_data = bpy.data.cameras.new("camera")
    cam_data.lens = 18
    cam_data.clip_end = 1000
    cam = bpy.data.objects.new("camera", cam_data)
    cam.location = (0, -half * 0.8, -depth * 0.45)
    cam.rotation_euler = (math.radians(100), 0, 0)  # looking along +y, 10 degrees up
    bpy.context.scene.collection.objects.link(cam)
    bpy.context.scene.camera = cam
    print("caustab_volume: bounds x %.4g .. %.4g, y %.4g .. %.4g, depth %.4g .. %.4g m; %d x %d copies" % (x0, x1, y0, y1, z0, z1, k, k))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    args = parse(argv)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    vol, dx, dz = load_volume(args["vdb"])
    setup_render(args, args["probe"] is not None)
    if args["probe"]:
        probe_scene(args, vol, dx)
    else:
        art_scene(args, vol, dx, dz)
    bpy.ops.render.render(write_still=True)
    print("caustab_volume: wrote %s" % args["out"])


main()
