// Planning scenes from messages (see scene.hpp).
#include "heed/planner/scene.hpp"

namespace heed::planner {

HumanModel human_from_facts(const msg::HumanFacts& facts) {
  HumanModel h;
  h.id = facts.id;
  h.facts = facts;
  h.pelvis = geometry::to_eigen(facts.pelvis);
  h.feet = Eigen::Vector3d(h.pelvis.x(), h.pelvis.y(), 0.0);
  h.head = h.pelvis + Eigen::Vector3d(0, 0, 0.65);
  h.gaze = geometry::to_eigen(facts.gaze);
  if (h.gaze.norm() < 1e-9) h.gaze = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d shoulders = h.pelvis + Eigen::Vector3d(0, 0, 0.45);
  h.body.push_back({h.feet + Eigen::Vector3d(0, 0, 0.15), shoulders, 0.18});  // legs and torso
  h.body.push_back({h.head, h.head, 0.12});                                   // head
  // Shoulder points beside the torso, across the gaze direction.
  Eigen::Vector3d side = Eigen::Vector3d::UnitZ().cross(h.gaze);
  side.z() = 0.0;
  if (side.norm() < 1e-9) side = Eigen::Vector3d::UnitY();
  side.normalize();
  for (int hand = 0; hand < 2; ++hand) {
    const Eigen::Vector3d shoulder = shoulders + (hand == 0 ? 0.2 : -0.2) * side;
    const Eigen::Vector3d position = geometry::to_eigen(facts.hands[static_cast<std::size_t>(hand)].position);
    if (position.norm() < 1e-9) continue;  // no hand reported
    h.body.push_back({shoulder, position, 0.04});  // heed's human model: forearm 0.04, hand 0.035
  }
  return h;
}

Solid solid_from_object(const msg::ObjectFacts& object) {
  Solid s;
  s.id = object.id;
  s.shape = object.shape == msg::ObjectShape::Box ? SolidShape::Box : SolidShape::Cylinder;
  s.size = geometry::to_eigen(object.size);
  s.pose = geometry::to_eigen(object.pose);
  return s;
}

std::vector<Solid> solids_from_fixture(const msg::FixtureFacts& fixture) {
  const Eigen::Isometry3d pose = geometry::to_eigen(fixture.pose);
  const Eigen::Vector3d size = geometry::to_eigen(fixture.size);
  if (fixture.kind != "basket") return {Solid{fixture.id, SolidShape::Box, size, pose}};
  // Floor and four walls, 1 cm thick; the pose is the centre of the basket's box.
  constexpr double wall = 0.01;
  std::vector<Solid> parts;
  auto part = [&](const Eigen::Vector3d& offset, const Eigen::Vector3d& extents) {
    Eigen::Isometry3d p = pose;
    p.translation() += pose.linear() * offset;
    parts.push_back(Solid{fixture.id, SolidShape::Box, extents, p});
  };
  part({0, 0, -0.5 * size.z() + 0.5 * wall}, {size.x(), size.y(), wall});
  part({0.5 * size.x() - 0.5 * wall, 0, 0}, {wall, size.y(), size.z()});
  part({-0.5 * size.x() + 0.5 * wall, 0, 0}, {wall, size.y(), size.z()});
  part({0, 0.5 * size.y() - 0.5 * wall, 0}, {size.x(), wall, size.z()});
  part({0, -0.5 * size.y() + 0.5 * wall, 0}, {size.x(), wall, size.z()});
  return parts;
}

void add_fixture(PlanningScene& scene, const msg::FixtureFacts& fixture) {
  for (auto& s : solids_from_fixture(fixture)) scene.fixtures.push_back(std::move(s));
  const Solid outer{fixture.id, SolidShape::Box, geometry::to_eigen(fixture.size), geometry::to_eigen(fixture.pose)};
  if (fixture.kind == "basket") scene.containers.push_back(outer);
  if (fixture.kind == "table") scene.supports.push_back(outer);
}

}  // namespace heed::planner
