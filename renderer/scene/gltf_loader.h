// glTF 2.0 (.gltf or .glb) to Scene. Supported: triangle meshes (indexed or
// not, strips and fans), node hierarchy (TRS and matrix), node animation
// (translation, rotation, scale, morph weights; LINEAR, STEP, CUBICSPLINE)
// in clips, skins and morph targets, perspective cameras (a default one when
// the file has none), KHR_lights_punctual, emissive materials and textures
// (+ KHR_materials_emissive_strength), KHR_materials_specular and _ior, base
// color factor and texture (external or embedded). Anything else is warned
// about once, by name.
// Every error is an InputError naming the file and the JSON pointer.
#pragma once

#include <string>

#include "renderer/scene/scene.h"

namespace trc {

Scene load_gltf(const std::string& path);

}  // namespace trc
