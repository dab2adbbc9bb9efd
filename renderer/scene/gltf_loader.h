// glTF 2.0 (.gltf or .glb) to Scene. Supported: triangle meshes (indexed or
// not, strips and fans), node hierarchy (TRS and matrix), node animation
// (translation, rotation, scale; LINEAR, STEP, CUBICSPLINE), perspective
// cameras, KHR_lights_punctual, emissive materials (+ KHR_materials_emissive_strength),
// base color factor and texture. Anything else is warned about once, by name.
// Every error is an InputError naming the file and the JSON pointer.
#pragma once

#include <string>

#include "renderer/scene/scene.h"

namespace trc {

Scene load_gltf(const std::string& path);

}  // namespace trc
