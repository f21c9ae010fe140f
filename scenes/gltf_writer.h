// Writes a SceneModel as one self-contained glTF 2.0 file (.gltf JSON, the binary buffer embedded
// as a base64 data URI): one node, mesh and material per Mesh, positions/normals float32, indices
// uint32, no node transforms (vertices are already in world coordinates).
#pragma once
#include <string>

#include "scenes/mesh.h"

namespace nlos::scenes {

// The glTF document as a JSON string. Throws InputError for an empty scene, a mesh without
// triangles, an index out of range or a non-finite vertex.
std::string gltf_json(const SceneModel& scene);

// Writes gltf_json(scene) to `path` atomically (temporary name, then rename): a failure leaves
// nothing behind. Throws InputError naming `path` if it cannot be written.
void write_gltf(const SceneModel& scene, const std::string& path);

// Standard base64 (RFC 4648, with padding).
std::string base64_encode(const unsigned char* data, std::size_t size);

}  // namespace nlos::scenes
