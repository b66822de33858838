#pragma once
// The benchmarks' --hypotheses / POSE6D_DUMP output: every refined hypothesis of a target with what a
// score could be made of (votes, ICP report, ADD(-S) / d, and check_depth's counts front, unknown,
// occluded, violation, outline, agree for four settings: t = the defaults, l = a 1 cm tolerance
// floor, t4 / l4 = the same with a 4-pixel outline window) (bench/eval_register_clutter.cpp, bench/eval_register_lmo.cpp).
#include <fstream>
#include <utility>

#include <nlohmann/json.hpp>

#include "pose6d/evaluate/pose_error.hpp"
#include "pose6d/refine/icp.hpp"
#include "pose6d/registration/depth_check.hpp"
#include "pose6d/registration/register_object.hpp"

namespace pose6d::bench {

// --hypotheses FILE: every refined hypothesis of a target (the first max_hypotheses PPF clusters,
// each refined by the same ICP), with what a score could be made of, one JSON line each: for
// choosing the score on a tuning seed outside this program.
inline void dump_hypotheses(const registration::RegistrationModel& rm, const registration::RegistrationScene& scene,
                     const registration::RegisterParams& params, const model::ObjectModel& m, const Eigen::Isometry3d& T_gt,
                     int frame, double visib, int max_hypotheses, std::ofstream& out) {
  const registration::PpfScene ppf_scene = registration::make_ppf_scene(
      scene.normals_cloud, rm.ppf->params().sampling_rel * rm.diameter_m, scene.keep.empty() ? nullptr : &scene.keep);
  registration::PpfMatchParams match = params.match;
  match.max_hypotheses = max_hypotheses;
  const std::vector<registration::PpfHypothesis> hyps = registration::match_ppf(*rm.ppf, ppf_scene, match);
  registration::DepthCheckParams tight, loose, tight4, loose4;
  loose.min_tolerance_m = loose4.min_tolerance_m = 0.01;
  tight4.outline_window_px = loose4.outline_window_px = 4;
  for (std::size_t h = 0; h < hyps.size(); ++h) {
    const refine::IcpResult icp =
        refine::icp_projective(rm.icp_points, scene.cloud, *scene.camera, hyps[h].T_cam_obj, params.icp);
    nlohmann::json j = {{"frame", frame}, {"obj_id", m.obj_id}, {"visib", visib}, {"rank", h},
                        {"votes", hyps[h].votes}, {"ok", icp.ok()}, {"diameter", m.diameter_m}};
    if (icp.ok()) {
      j["add_rel"] = evaluate::add_s_error(icp.T, T_gt, m) / m.diameter_m;
      j["inliers"] = icp.inlier_fraction;
      j["rms_m"] = icp.rms_m;
      j["pairs"] = icp.pairs;
      j["candidates"] = icp.candidates;
      for (const auto& [name, dp] : {std::pair{"t", tight}, std::pair{"l", loose}, std::pair{"t4", tight4}, std::pair{"l4", loose4}}) {
        const registration::DepthCheck c = registration::check_depth(rm.icp_points, icp.T, scene, dp);
        j[name] = {c.front, c.unknown, c.occluded, c.violation, c.outline, c.agree};
      }
    }
    out << j.dump() << "\n";
  }
}

}  // namespace pose6d::bench
