#pragma once
// Objects that hold smaller ones (a can in a bowl, parts in a tray): one rule for what the plane
// locator reports.
//
// The clustering sees a container and its content as one surface, and the surface-break split
// ([LCCP]-style convexity) cuts it wherever it is concave: between the can and the bowl's bottom,
// but also between the bowl's inner walls and its bottom, so that a bowl came out as one to three
// fragments beside its content. The rule, applied to the located boxes:
//   B is in A     when B's footprint is the smaller, B's box centre stands in A's footprint grown
//                 by footprint_margin_m, and B's base (its lowest points above the support plane)
//                 is below A's rim (A's height) by more than rim_margin_m: B stands inside A, not
//                 on it (a box stacked on another has its base at the lower box's top, and stays
//                 an object of its own);
//   a piece of A  such a B whose top is within piece_tolerance_m of A's rim and of whose points
//                 at least min_piece_inside_fraction stand in A's grown footprint (a wall or the
//                 inside of A that the split cut off): it is joined to A, whose box is measured
//                 again on all its points, and the rule runs again;
//                 A B with fewer than min_content_points points is a piece whatever its top: it is
//                 a scrap of A's own surface (an inner wall's corner), too small for an object;
//   content of A  such a B whose top is higher or lower than the rim, with at least
//                 min_inside_fraction of its points in A's grown footprint (points, not B's
//                 rectangle): an object of its own, reported as held by A, and A lists it among
//                 its contents.
// Each B takes the largest A it lies in. A content's box still reaches down to the support plane
// (its base inside the container is not measured).
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pose6d::estimate {

struct ContainerParams {
  bool enabled = true;  // off: every cluster is an object of its own, as the split left it
  // B's points may stand this far outside A's footprint (metres): A's footprint lacks what the
  // split cut off (a tray whose back wall is a fragment of its own measured 11 mm short on the
  // rendered D435 frames), and edges are noisy. A thin object within this of a larger one's side,
  // standing lower than its top, counts as in it.
  double footprint_margin_m = 0.02;
  // The share of a content's points that must stand in A's grown footprint (flying pixels aside).
  double min_inside_fraction = 0.9;
  // The share for a piece. Half (a container's footprint lacks the piece's part) joined a
  // 0.2 x 0.08 m "piece" to a rendered tray that moved its box 4 cm off the tray and its can out.
  double min_piece_inside_fraction = 0.9;
  // B's base must be this far below A's rim (metres); D435 noise at 1 m is a few millimetres.
  double rim_margin_m = 0.01;
  // B's base: this quantile of its points' heights above the plane (a few flying pixels below it
  // do not count).
  double base_quantile = 0.02;
  // B is a piece of A when its top is within this of A's rim (metres); a content must stand out of
  // it or stay below it by more.
  double piece_tolerance_m = 0.015;
  // A B inside A with fewer measured points than this is a piece of A, not its content: on the
  // rendered D435 trays the split left 80-point scraps of an inner wall (42 x 15 x 34 mm) that
  // the rim test took for contents; a can in the tray had 2000 or more.
  std::size_t min_content_points = 150;

  // Throws InvalidArgument naming the field unless the three distances are finite and >= 0 and
  // base_quantile and the two fractions are in [0, 1].
  void validate() const;
  void validate(const std::string& path) const;
};

// A located box as the rule sees it: z along the support plane's normal, its bottom face on the
// plane, length along x (metres).
struct PlacedBox {
  Eigen::Isometry3d T_cam_obj = Eigen::Isometry3d::Identity();
  double length = 0, width = 0, height = 0;
};

// The measured points of box k (camera frame, metres).
using BoxPoints = std::function<std::vector<Eigen::Vector3d>(std::size_t k)>;

enum class ContainerRole : std::uint8_t { object, piece, content };

struct ContainerRelation {
  ContainerRole role = ContainerRole::object;
  std::size_t container = 0;  // for a piece or a content: the index of the box it lies in
};

// The role of every box. points_of(k) is asked (once) only for a box whose centre lies in a larger
// box's grown footprint. Throws what params.validate() throws.
std::vector<ContainerRelation> relate_containers(const std::vector<PlacedBox>& boxes, const BoxPoints& points_of,
                                                 const ContainerParams& params);

}  // namespace pose6d::estimate
