// caustab_scene.inc -- what both scenes share. Scenes are in meters, y up,
// the mean water level at y = 0. A caustab table lives in "table space":
// (x, y, depth) with depth positive down; Table_To_World maps it to POV
// world (x, -depth, y): table y runs along world +z.
#declare Table_To_World = transform { matrix <1, 0, 0,  0, 0, 1,  0, -1, 0,  0, 0, 0> }

// Clear pool water: absorption per meter (red goes first), after
// Pope & Fry 1997 / Smith & Baker 1981 for pure water, rounded up.
#declare Water_Absorption = <0.35, 0.07, 0.03>;
#macro Water_Transmission(Depth) <exp(-Water_Absorption.x * Depth), exp(-Water_Absorption.y * Depth), exp(-Water_Absorption.z * Depth)> #end

// The caustic slice of a table as a floor pigment in table space (the image
// lies in the table's x-y plane, tiled every Tile meters). Image row j is
// table y = j dx (top row first), hence the flip.
#macro Caustic_Pigment(File, Tile)
  pigment { image_map { exr File gamma 1 interpolate 2 } scale <Tile, -Tile, 1> translate <0, Tile, 0> }
#end
