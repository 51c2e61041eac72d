// underwater.pov -- under water, looking across a pool: the caustic table
// as a volume lights the water itself, so light shafts show how the light
// focuses with depth, and the floor is lit by the slice at its depth.
// Tables (scripts/render.sh builds them, reading Floor_Depth from here):
//   uw_volume.df3: caustab build --depths 0:Floor_Depth:COUNT --out-size M -o uw_volume.df3
//                  (coarse laterally, only over the water's depth range)
//   uw_floor.exr:  caustab build --depth Floor_Depth -o uw_floor.exr (full resolution)
// Animation: clock 0..1 spans one loop of both tables.
#version 3.7;
#ifndef (Floor_Depth) #declare Floor_Depth = 2.5; #end  // meters below the water level
#include "uw_volume.inc"
#include "uw_floor.inc"
#include "caustab_scene.inc"

global_settings { assumed_gamma 1.0 max_trace_level 6 }

#declare Frame = uw_volume_Frame_Of(clock);
#declare Extent = 24;  // the water modelled around the camera [m]
#declare Sun = 1.6;

camera { location <Extent / 2, -1.0, 0.4> look_at <Extent / 2 + 0.4, -1.8, 5> angle 70 }
// far water fades to the colour of diffuse skylight scattered in it:
// radiance -> Haze_Emission / Haze_Absorption along long paths
#declare Haze_Absorption = <0.7, 0.32, 0.24>;
#declare Haze_Color = <0.03, 0.22, 0.32>;
background { rgb Haze_Color }

// the floor, lit by its caustic slice, dimmed by the water above it
box { <0, 0, Floor_Depth>, <Extent, Extent, Floor_Depth + 0.05>
  texture { Caustic_Pigment(uw_floor_Slice(uw_floor_Frame_Of(clock), 0), uw_floor_Tile)
            finish { ambient 0 diffuse 0 emission Sun * 0.5 * <0.8, 0.85, 0.8> * Water_Transmission(Floor_Depth) } }
  transform { Table_To_World } }

// the surface seen from below: bright, rippled
plane { -y, 0 texture { pigment { rgb <0.45, 0.7, 0.8> } finish { ambient 0 diffuse 0 emission 0.9 }
                        normal { waves 0.3 phase clock scale 0.3 } } }

// the water: in-scattered sunlight is proportional to the local irradiance,
// which is the caustic table times the transmission from the surface; the
// two density statements multiply. Absorption dims what reaches the eye.
#declare Shaft_Strength = 0.05;  // scattering per meter, times the phase function
box { <0, 0, uw_volume_Z0>, <Extent, Extent, uw_volume_Z1> hollow
  pigment { rgbt 1 }
  interior {
    media { absorption Haze_Absorption emission Haze_Absorption * Haze_Color }
    media {
      method 3 intervals 1 samples 24
      emission Sun * Shaft_Strength * uw_volume_Scale * <0.55, 0.9, 1.0>
      density { density_file df3 uw_volume_File(Frame) interpolate 1
                warp { repeat x } warp { repeat y }   // the tile repeats, in the unit cube
                scale uw_volume_Max - uw_volume_Min translate uw_volume_Min }
      density { gradient z color_map { [0 rgb Water_Transmission(uw_volume_Z0)] [1 rgb Water_Transmission(uw_volume_Z1)] }
                scale <1, 1, uw_volume_Z1 - uw_volume_Z0 + 1e-6> translate <0, 0, uw_volume_Z0> }
    }
  }
  transform { Table_To_World } }
