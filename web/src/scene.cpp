// WorldTruth -> foxglove.SceneUpdate / foxglove.FrameTransform (see scene.hpp).
#include "heed/web/scene.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

#include "heed/core/robot_model.hpp"
#include "heed/core/ros2.hpp"

namespace heed::web {
namespace {

using nlohmann::json;

json time_of(std::int64_t ns) {
  if (ns < 0) ns = 0;
  return {{"sec", ns / 1'000'000'000}, {"nsec", ns % 1'000'000'000}};
}
json vec(const msg::Vec3& v) { return {{"x", v[0]}, {"y", v[1]}, {"z", v[2]}}; }
json quat(const msg::Quat& q) { return {{"x", q[0]}, {"y", q[1]}, {"z", q[2]}, {"w", q[3]}}; }
json pose(const msg::Pose& p) { return {{"position", vec(p.position)}, {"orientation", quat(p.orientation)}}; }
json pose_at(const msg::Vec3& p) { return pose(msg::Pose{p, {0, 0, 0, 1}}); }
json color(double r, double g, double b, double a = 1.0) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

// The rotation taking +x onto the unit vector d (Foxglove arrows point along +x).
msg::Quat rotation_from_x(const msg::Vec3& d) {
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (n < 1e-9) return {0, 0, 0, 1};
  const double x = d[0] / n, y = d[1] / n, z = d[2] / n;
  // axis = x_hat × d = (0, -z, y), angle = acos(x)
  const double w = 1.0 + x;
  if (w < 1e-9) return {0, 0, 1, 0};  // opposite: half turn about z
  double q[4] = {0, -z, y, w};
  const double qn = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {0, q[1] / qn, q[2] / qn, q[3] / qn};
}

json entity(const std::string& id, std::int64_t stamp) {
  return {{"timestamp", time_of(stamp)}, {"frame_id", "world"}, {"id", id},
          {"lifetime", time_of(0)}, {"frame_locked", false}, {"metadata", json::array()},
          {"arrows", json::array()}, {"cubes", json::array()}, {"spheres", json::array()},
          {"cylinders", json::array()}, {"lines", json::array()}, {"triangles", json::array()},
          {"texts", json::array()}, {"models", json::array()}};
}

json line_strip(const std::vector<msg::Vec3>& points, double thickness, const json& c) {
  json pts = json::array();
  for (const auto& p : points) pts.push_back(vec(p));
  return {{"type", 0}, {"pose", pose(msg::Pose{})}, {"thickness", thickness}, {"scale_invariant", false},
          {"points", pts}, {"color", c}, {"colors", json::array()}, {"indices", json::array()}};
}

}  // namespace

std::string scene_update_json(const msg::WorldTruth& world, const std::string& target) {
  json entities = json::array();
  const auto stamp = world.stamp_ns;
  for (const auto& f : world.fixtures) {
    auto e = entity("fixture/" + f.id, stamp);
    const bool selected = !target.empty() && f.id == target;
    e["cubes"].push_back({{"pose", pose(f.pose)}, {"size", vec(f.size)},
                          {"color", f.kind == "basket" ? color(0.55, 0.4, 0.25, 0.8)
                                                       : color(0.75, 0.7, 0.6, selected ? 1.0 : 0.9)}});
    entities.push_back(std::move(e));
  }
  for (const auto& o : world.objects) {
    auto e = entity("object/" + o.id, stamp);
    const bool selected = !target.empty() && o.id == target;
    const auto c = selected ? color(1.0, 0.6, 0.0) : color(0.2, 0.5, 0.9);
    if (o.shape == msg::ObjectShape::Cylinder) {
      e["cylinders"].push_back({{"pose", pose(o.pose)},
                                {"size", vec({2 * o.size[0], 2 * o.size[1], o.size[2]})},
                                {"bottom_scale", 1.0}, {"top_scale", 1.0}, {"color", c}});
    } else {
      e["cubes"].push_back({{"pose", pose(o.pose)}, {"size", vec(o.size)}, {"color", c}});
    }
    e["texts"].push_back({{"pose", pose_at({o.pose.position[0], o.pose.position[1], o.pose.position[2] + 0.1})},
                          {"billboard", true}, {"font_size", 12.0}, {"scale_invariant", true},
                          {"color", color(1, 1, 1)}, {"text", o.id}});
    entities.push_back(std::move(e));
  }
  if (!world.robot_links.empty()) {
    auto e = entity("robot", stamp);
    std::vector<msg::Vec3> points;
    for (const auto& link : world.robot_links) {
      points.push_back(link.position);
      e["spheres"].push_back({{"pose", pose(link)}, {"size", vec({0.09, 0.09, 0.09})},
                              {"color", color(0.9, 0.9, 0.92)}});
    }
    e["lines"].push_back(line_strip(points, 0.07, color(0.85, 0.45, 0.1)));
    entities.push_back(std::move(e));
  }
  for (const auto& h : world.humans) {
    auto e = entity("human/" + h.id, stamp);
    for (const auto& j : h.joints) {
      e["spheres"].push_back({{"pose", pose_at(j.position)}, {"size", vec({0.06, 0.06, 0.06})},
                              {"color", color(0.3, 0.8, 0.4)}});
    }
    e["spheres"].push_back({{"pose", pose_at(h.head)}, {"size", vec({0.2, 0.2, 0.22})},
                            {"color", color(0.3, 0.8, 0.4)}});
    for (const auto& hand : h.hands) {
      e["spheres"].push_back({{"pose", pose_at(hand)}, {"size", vec({0.08, 0.08, 0.08})},
                              {"color", color(0.2, 0.7, 0.3)}});
    }
    e["lines"].push_back(line_strip({h.pelvis.position, h.head}, 0.08, color(0.3, 0.8, 0.4)));
    e["arrows"].push_back({{"pose", pose(msg::Pose{h.head, rotation_from_x(h.gaze)})},
                           {"shaft_length", 0.5}, {"shaft_diameter", 0.02}, {"head_length", 0.1},
                           {"head_diameter", 0.05}, {"color", color(1.0, 0.9, 0.2)}});
    e["texts"].push_back({{"pose", pose_at({h.head[0], h.head[1], h.head[2] + 0.25})}, {"billboard", true},
                          {"font_size", 14.0}, {"scale_invariant", true}, {"color", color(1, 1, 1)},
                          {"text", h.id}});
    entities.push_back(std::move(e));
  }
  return json{{"deletions", json::array()}, {"entities", entities}}.dump();
}

namespace {

json transform(const ros2::Time& stamp, const std::string& parent, const std::string& child,
               const std::array<double, 3>& p, const std::array<double, 4>& r) {
  return {{"timestamp", {{"sec", stamp.sec}, {"nsec", stamp.nanosec}}}, {"parent_frame_id", parent},
          {"child_frame_id", child}, {"translation", {{"x", p[0]}, {"y", p[1]}, {"z", p[2]}}},
          {"rotation", {{"x", r[0]}, {"y", r[1]}, {"z", r[2]}, {"w", r[3]}}}};
}

}  // namespace

struct RobotFrames::Impl {
  const model::RobotModel& robot;
  ros2::TransformTree tree;
  ros2::JointNames names;
  mutable std::vector<ros2::Transform> transforms;
  explicit Impl(const model::RobotModel& r) : robot(r), tree(r), names(r) {}
};

RobotFrames::RobotFrames(const model::RobotModel& robot) : impl_(std::make_unique<Impl>(robot)) {}
RobotFrames::~RobotFrames() = default;

std::string RobotFrames::transforms_json(const msg::JointState& joints, const msg::Pose& base) const {
  impl_->tree.compute(joints, impl_->transforms);
  const ros2::Time stamp = ros2::time_from_ns(joints.stamp_ns);
  json list = json::array();
  list.push_back(transform(stamp, "world", impl_->robot.link(impl_->robot.root_link()).name, base.position,
                           base.orientation));
  for (const auto& t : impl_->transforms)
    list.push_back(transform(t.stamp, t.frame_id, t.child_frame_id, t.translation, t.rotation));
  return json{{"transforms", list}}.dump();
}

std::string RobotFrames::joint_states_json(const msg::JointState& joints) const {
  const ros2::JointState ros = ros2::from_heed(joints, impl_->names);
  json list = json::array();
  for (std::size_t j = 0; j < ros.name.size(); ++j)
    list.push_back({{"name", ros.name[j]}, {"position", ros.position[j]}, {"velocity", ros.velocity[j]}});
  return json{{"timestamp", {{"sec", ros.stamp.sec}, {"nsec", ros.stamp.nanosec}}}, {"joints", list}}.dump();
}

std::string robot_description_json(const std::string& urdf) { return json{{"data", urdf}}.dump(); }

namespace {
json number() { return {{"type", "number"}}; }
json object(json properties) {
  json required = json::array();
  for (const auto& [k, v] : properties.items()) required.push_back(k);
  return {{"type", "object"}, {"properties", std::move(properties)}, {"required", required}};
}
json array_of(json items) { return {{"type", "array"}, {"items", std::move(items)}}; }
json time_schema() { return object({{"sec", {{"type", "integer"}}}, {"nsec", {{"type", "integer"}}}}); }
json vec3_schema() { return object({{"x", number()}, {"y", number()}, {"z", number()}}); }
json quat_schema() { return object({{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}}); }
json pose_schema() { return object({{"position", vec3_schema()}, {"orientation", quat_schema()}}); }
json color_schema() { return object({{"r", number()}, {"g", number()}, {"b", number()}, {"a", number()}}); }
}  // namespace

std::string scene_update_schema() {
  const json shape = object({{"pose", pose_schema()}, {"size", vec3_schema()}, {"color", color_schema()}});
  json cylinder = shape;
  cylinder["properties"]["bottom_scale"] = number();
  cylinder["properties"]["top_scale"] = number();
  const json arrow = object({{"pose", pose_schema()}, {"shaft_length", number()}, {"shaft_diameter", number()},
                             {"head_length", number()}, {"head_diameter", number()}, {"color", color_schema()}});
  const json line = object({{"type", {{"type", "integer"}, {"enum", {0, 1, 2}}}}, {"pose", pose_schema()},
                            {"thickness", number()}, {"scale_invariant", {{"type", "boolean"}}},
                            {"points", array_of(vec3_schema())}, {"color", color_schema()},
                            {"colors", array_of(color_schema())}, {"indices", array_of({{"type", "integer"}})}});
  const json text = object({{"pose", pose_schema()}, {"billboard", {{"type", "boolean"}}}, {"font_size", number()},
                            {"scale_invariant", {{"type", "boolean"}}}, {"color", color_schema()},
                            {"text", {{"type", "string"}}}});
  json ent = object({{"timestamp", time_schema()}, {"frame_id", {{"type", "string"}}}, {"id", {{"type", "string"}}},
                     {"lifetime", time_schema()}, {"frame_locked", {{"type", "boolean"}}},
                     {"metadata", array_of(object({{"key", {{"type", "string"}}}, {"value", {{"type", "string"}}}}))},
                     {"arrows", array_of(arrow)}, {"cubes", array_of(shape)}, {"spheres", array_of(shape)},
                     {"cylinders", array_of(cylinder)}, {"lines", array_of(line)},
                     {"triangles", array_of({{"type", "object"}})}, {"texts", array_of(text)},
                     {"models", array_of({{"type", "object"}})}});
  const json deletion = object({{"timestamp", time_schema()}, {"type", {{"type", "integer"}}}, {"id", {{"type", "string"}}}});
  json schema = object({{"deletions", array_of(deletion)}, {"entities", array_of(ent)}});
  schema["title"] = "foxglove.SceneUpdate";
  return schema.dump();
}

std::string frame_transforms_schema() {
  const json one = object({{"timestamp", time_schema()}, {"parent_frame_id", {{"type", "string"}}},
                           {"child_frame_id", {{"type", "string"}}}, {"translation", vec3_schema()},
                           {"rotation", quat_schema()}});
  json schema = object({{"transforms", array_of(one)}});
  schema["title"] = "foxglove.FrameTransforms";
  return schema.dump();
}

std::string joint_states_schema() {
  const json joint = object({{"name", {{"type", "string"}}}, {"position", number()}, {"velocity", number()}});
  json schema = object({{"timestamp", time_schema()}, {"joints", array_of(joint)}});
  schema["title"] = "foxglove.JointStates";
  return schema.dump();
}

std::string string_schema() {
  json schema = object({{"data", {{"type", "string"}}}});
  schema["title"] = "std_msgs/msg/String";
  return schema.dump();
}

}  // namespace heed::web
