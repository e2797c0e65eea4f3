// The cell as Foxglove's well-known types: foxglove.SceneUpdate (table, basket,
// objects, robot links, humans with their gaze, the selected target) and
// foxglove.FrameTransform (world -> base and every robot link), built from
// WorldTruth and the attention state, as JSON for the Foxglove bridge and MCAP.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "heed/core/messages.hpp"

namespace heed::web {

// The JSON text of a foxglove.SceneUpdate. `target` is the id of the object or
// fixture the executive works on ("" if none); it is drawn highlighted.
std::string scene_update_json(const msg::WorldTruth& world, const std::string& target);
// One foxglove.FrameTransform JSON text per robot link ("world" -> "link_<i>").
std::vector<std::string> frame_transforms_json(const msg::WorldTruth& world);

// JSON Schemas (jsonschema encoding) of the two Foxglove types, as text.
std::string scene_update_schema();
std::string frame_transform_schema();

}  // namespace heed::web
