// The GL backend's GLSL sources, embedded at build time from shaders/*.glsl by
// cmake/HandtrackShaders.cmake (the generated definitions live in the build tree), so an
// installed library never reads shader files.
#pragma once

namespace handtrack::gl::shaders {

extern const char primitive_vert[];  // shaders/primitive.vert.glsl: impostor quads
extern const char primitive_frag[];  // shaders/primitive.frag.glsl: exact ray casting
extern const char compare_comp[];    // shaders/compare.comp.glsl: Eq. 2 compare + reduction
extern const char mesh_vert[];       // shaders/mesh.vert.glsl: instanced unit meshes (option)
extern const char mesh_frag[];       // shaders/mesh.frag.glsl: their interpolated depth

}  // namespace handtrack::gl::shaders
