// io/scene_reader.hpp -- reads a scene file (TOML) into a SceneSpec, checking every key, type,
// unit and reference. Errors throw InputError("file:line:column: key: message").
// The format is documented in scenes/README.md.
#pragma once

#include <string>

#include "scenes/scene_spec.hpp"

namespace blunt {

SceneSpec read_scene_file(const std::string& path);
// Same, from text; `name` stands for the file in messages.
SceneSpec read_scene_string(const std::string& text, const std::string& name);

}  // namespace blunt
