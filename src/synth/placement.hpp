#pragma once
// Objects put down at random on a flat top, each in one of its resting poses, none touching another
// (private header): the one placement loop of the tabletop and room layouts (scene_layout.hpp,
// room_layout.hpp).
#include <Eigen/Core>
#include <vector>

#include "pose6d/synth/scene_layout.hpp"
#include "pose6d/synth/synth_object.hpp"
#include "random.hpp"

namespace pose6d::synth::detail {

struct PlacementArea {
  // Object origins uniform in [-half_x_m, half_x_m] x [-half_y_m, half_y_m] on the top (z = 0).
  double half_x_m = 0, half_y_m = 0;
  // The whole outline, not only the origin, inside that rectangle (a table top's edges).
  bool outline_inside = false;
  double min_gap_m = 0;  // clearance between footprints
  int max_tries = 1;     // positions tried per object before it is left out
};

// Places `count` objects: distinct models while they last (a random draw from those not used yet),
// then a fresh round; per try a resting pose by its probability, a yaw, a position; kept when its
// footprint (hulls[m] rotated) keeps min_gap_m from those placed, resting with its lowest vertex at
// z = 0. Appends to `placed`; returns how many found no place.
int place_resting_objects(const std::vector<SynthObject>& models, const std::vector<std::vector<Eigen::Vector3d>>& hulls,
                          int count, const PlacementArea& area, Rng& rng, std::vector<PlacedObject>& placed);

}  // namespace pose6d::synth::detail
