// trajectory.json (schema mechfab.trajectory/1): the simulate stage's output.
#include <nlohmann/json.hpp>

#include "mechfab/stage_io.hpp"

namespace mechfab {

std::string trajectory_to_json(const Trajectory& t) {
  using ordered = nlohmann::ordered_json;
  ordered doc;
  doc["schema"] = "mechfab.trajectory/1";
  doc["units"] = "scene SI: metres, radians, seconds, newtons";
  doc["geoms"] = t.geoms;
  ordered joints = ordered::array();
  for (const TrajectoryJoint& j : t.joints) {
    joints.push_back(ordered{{"kind", j.kind == TrajectoryJoint::Kind::Hinge ? "hinge" : "fixjoint"},
                             {"index", j.index},
                             {"geom0", j.geom0},
                             {"geom1", j.geom1},
                             {"background", j.background}});
    if (j.saved_gap_m > 0) joints.back()["saved_gap_m"] = j.saved_gap_m;  // only stretched ones: older dumps stay as they were
  }
  doc["joints"] = std::move(joints);
  doc["duration_s"] = t.duration_s;
  doc["period_found"] = t.period_found;
  doc["period_start_s"] = t.period_start_s;
  doc["stop_reason"] = t.stop_reason;
  doc["max_relative_step_m"] = t.max_relative_step_m;
  doc["moved"] = t.moved;
  if (!t.settled.empty() || t.settle_s > 0) {  // only scenes that settled: older dumps stay as they were
    doc["settle_s"] = t.settle_s;
    ordered settled = ordered::array();
    for (const SettleMove& m : t.settled) settled.push_back(ordered{{"geom", m.geom}, {"moved_m", m.moved_m}});
    doc["settled"] = std::move(settled);
  }
  // The frames are dumped one by one after the rest: one document of every frame would hold
  // each number as a JSON node (1000 parts over 6000 frames: 4 GB for a 500 MB file). The
  // text is the same as the whole document's dump, "frames" being its last key.
  doc["frames"] = ordered::array();
  std::string out = doc.dump();
  out.resize(out.size() - 2);  // "]}"
  for (std::size_t k = 0; k < t.frames.size(); ++k) {
    const Frame& f = t.frames[k];
    ordered o;
    o["t"] = f.time_s;
    ordered poses = ordered::array();
    for (const Pose2& p : f.poses) poses.push_back(ordered::array({p.x_m, p.y_m, p.angle_rad}));
    o["poses"] = std::move(poses);
    ordered contacts = ordered::array();
    for (const FrameContact& c : f.contacts) contacts.push_back(ordered::array({c.a, c.b}));
    o["contacts"] = std::move(contacts);
    ordered loads = ordered::array();
    for (const JointLoad& l : f.loads)
      loads.push_back(ordered{{"joint", l.joint},
                              {"force_n", ordered::array({l.force_n.x, l.force_n.y})},
                              {"point_m", ordered::array({l.point_m.x, l.point_m.y})}});
    o["loads"] = std::move(loads);
    if (!f.contact_loads.empty()) {  // only where a background geom is touched: most frames have none
      ordered pushes = ordered::array();
      for (const ContactLoad& l : f.contact_loads)
        pushes.push_back(ordered{{"background", l.background},
                                 {"part", l.part},
                                 {"force_n", ordered::array({l.force_n.x, l.force_n.y})},
                                 {"point_m", ordered::array({l.point_m.x, l.point_m.y})}});
      o["contact_loads"] = std::move(pushes);
    }
    if (k) out += ',';
    out += o.dump();
  }
  out += "]}\n";
  return out;
}

Result<Trajectory> trajectory_from_json(std::string_view text) {
  try {
    const nlohmann::json doc = nlohmann::json::parse(text);
    if (doc.at("schema") != "mechfab.trajectory/1") return make_error(ErrorCode::BadInput, "trajectory: not mechfab.trajectory/1");
    Trajectory t;
    t.geoms = doc.at("geoms").get<std::vector<GeomId>>();
    for (const auto& j : doc.at("joints")) {
      const std::string kind = j.at("kind");
      if (kind != "hinge" && kind != "fixjoint") return make_error(ErrorCode::BadInput, "trajectory: joint kind " + kind);
      t.joints.push_back({kind == "hinge" ? TrajectoryJoint::Kind::Hinge : TrajectoryJoint::Kind::Fixed, j.at("index"),
                          j.at("geom0"), j.at("geom1"), j.at("background"), j.value("saved_gap_m", 0.0)});
    }
    t.duration_s = doc.at("duration_s");
    t.period_found = doc.at("period_found");
    t.period_start_s = doc.at("period_start_s");
    t.stop_reason = doc.at("stop_reason");
    t.max_relative_step_m = doc.at("max_relative_step_m");
    t.moved = doc.at("moved");
    if (doc.contains("settle_s")) {
      t.settle_s = doc.at("settle_s");
      for (const auto& m : doc.at("settled")) t.settled.push_back({m.at("geom"), m.at("moved_m")});
    }
    for (const auto& f : doc.at("frames")) {
      Frame fr;
      fr.time_s = f.at("t");
      for (const auto& p : f.at("poses")) fr.poses.push_back({p.at(0), p.at(1), p.at(2)});
      if (fr.poses.size() != t.geoms.size()) return make_error(ErrorCode::BadInput, "trajectory: a frame's poses do not match the geoms");
      for (const auto& c : f.at("contacts")) fr.contacts.push_back({c.at(0), c.at(1)});
      for (const auto& l : f.at("loads"))
        fr.loads.push_back({l.at("joint"), {l.at("force_n").at(0), l.at("force_n").at(1)},
                            {l.at("point_m").at(0), l.at("point_m").at(1)}});
      if (f.contains("contact_loads"))
        for (const auto& l : f.at("contact_loads"))
          fr.contact_loads.push_back({l.at("background"), l.at("part"), {l.at("force_n").at(0), l.at("force_n").at(1)},
                                      {l.at("point_m").at(0), l.at("point_m").at(1)}});
      t.frames.push_back(std::move(fr));
    }
    return t;
  } catch (const nlohmann::json::exception& e) {
    return make_error(ErrorCode::BadInput, std::string("trajectory: ") + e.what());
  }
}

}  // namespace mechfab
