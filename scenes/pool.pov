// pool.pov -- a swimming pool seen from its edge: the floor, at Floor_Depth,
// is lit by the caustic slice caustab computed at exactly that depth,
// tiled across the floor; the rippled water surface refracts it.
// Tables (scripts/render.sh builds them, reading Floor_Depth from here):
//   pool_floor.exr: caustab build --depth Floor_Depth --loop T --frames F -o pool_floor.exr
// Animation: clock 0..1 spans one loop; +KFI1 +KFF<F> +KC repeats exactly.
#version 3.7;
#ifndef (Floor_Depth) #declare Floor_Depth = 1.4; #end  // meters below the water level
#include "pool_floor.inc"
#include "caustab_scene.inc"

global_settings { assumed_gamma 1.0 max_trace_level 12 }

#declare Frame = pool_floor_Frame_Of(clock);
#declare Pool_W = 5;   // x extent [m]
#declare Pool_L = 10;  // table y / world z extent [m]
#declare Sun = 1.6;

camera { location <Pool_W / 2, 1.9, -0.6> look_at <Pool_W / 2, -Floor_Depth, 3.2> angle 58 }
light_source { <-20, 100, -30> rgb Sun parallel point_at <0, 0, 0> }
sky_sphere { pigment { gradient y color_map { [0 rgb <0.75, 0.85, 0.95>] [0.4 rgb <0.35, 0.55, 0.9>] } } }

// the floor: caustic irradiance x tile albedo x the light lost on the way down
#declare Floor_Albedo = <0.78, 0.86, 0.88>;
box { <0, 0, Floor_Depth>, <Pool_W, Pool_L, Floor_Depth + 0.05>
  texture { Caustic_Pigment(pool_floor_Slice(Frame, 0), pool_floor_Tile)
            finish { ambient 0 diffuse 0 emission Sun * 0.55 * Floor_Albedo * Water_Transmission(Floor_Depth) } }
  transform { Table_To_World } }

// walls and deck
#declare Tiles = texture { pigment { rgb <0.55, 0.75, 0.8> } finish { ambient 0.15 diffuse 0.7 } }
union {
  box { <-0.3, -Floor_Depth - 0.1, -0.3>, <0, 0.1, Pool_L + 0.3> }
  box { <Pool_W, -Floor_Depth - 0.1, -0.3>, <Pool_W + 0.3, 0.1, Pool_L + 0.3> }
  box { <-0.3, -Floor_Depth - 0.1, Pool_L>, <Pool_W + 0.3, 0.1, Pool_L + 0.3> }
  box { <-0.3, -Floor_Depth - 0.1, -0.3>, <Pool_W + 0.3, 0.1, 0> }
  texture { Tiles } }
box { <-6, 0.1, -6>, <Pool_W + 6, 0.12, Pool_L + 6> clipped_by { box { <-0.3, 0, -0.3>, <Pool_W + 0.3, 1, Pool_L + 0.3> inverse } }
  pigment { rgb <0.82, 0.8, 0.74> } finish { ambient 0.1 diffuse 0.8 } }

// the water: refracting, rippled, absorbing
box { <0.001, -Floor_Depth - 0.01, 0.001>, <Pool_W - 0.001, 0, Pool_L - 0.001>
  texture { pigment { rgbf <1, 1, 1, 1> }
            finish { ambient 0 diffuse 0 specular 0.8 roughness 0.002 reflection { 0.02, 1 fresnel on } conserve_energy }
            normal { waves 0.04 frequency 1 phase clock scale 0.35 } }  // phase has period 1: loops
  interior { ior 1.333 fade_distance 1 / Water_Absorption.y fade_power 1001 fade_color <0.4, 0.9, 0.95> } }
