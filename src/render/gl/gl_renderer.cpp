// The GL backend: every hypothesis of a pass is drawn into its own tile of one render target
// with one instanced draw, compared with the observation and summed on the GPU; three numbers
// per hypothesis come back.
//
// Pass layout. The render target is a grid of `columns × rows` tiles of the observation's size
// (64 tiles of 64×64 by default: RendererOptions::gl_hypotheses_per_pass), an R32F colour
// texture of linear depth in mm (0 = no surface) with a DEPTH_COMPONENT32F depth buffer. A batch
// larger than one pass is split into several passes that reuse the target.
//
// Primitives are ray-cast impostors (docs/performance.md says why, with figures): the raw
// PrimitiveInstance array of the pass is uploaded to a shader storage buffer (orphaned first:
// updating a buffer the GPU may still read made llvmpipe fault pages on every pass) and drawn
// as one instanced triangle strip of four vertices per primitive. The vertex shader computes
// the primitive's exact screen rectangle and ray-casting coefficients in double precision, as
// the CPU backend's front end does; the fragment shader solves the quadric exactly at each
// pixel centre with the CPU kernels' float arithmetic and writes linear depth, the depth test
// keeping the nearest surface.
//
// Compare and reduction: a compute shader, one work group per hypothesis, reads the tile and
// the observation (an RG32F texture uploaded once per setObservation()) and writes the three
// sums of Eq. 2 into a storage buffer, read back once per score() call.
//
// Threads: every public call makes the renderer's context current on the calling thread and
// restores the previous binding on return, so a renderer may move between threads (one at a
// time) and several renderers may share a process. bindThread() keeps the context current
// across calls (ScopedCurrent then finds it current and does nothing), which saves two
// eglMakeCurrent per call: the Tracker holds such a binding for each frame.
#include "render/gl/gl_renderer.hpp"

#include <handtrack/errors.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "render/gl/egl_context.hpp"
#include "render/gl/gl_api.hpp"
#include "render/gl/gl_objects.hpp"
#include "render/gl/shaders.hpp"
#include "render/observation_layout.hpp"
#include "render/prepare.hpp"

namespace handtrack::gl {

namespace {

static_assert(sizeof(PrimitiveInstance) == 17 * 4,
              "the vertex shader reads PrimitiveInstance as 17 32-bit words");

// One hypothesis' sums as compare.comp.glsl writes them (std430).
struct GpuSums {
  float depth;
  std::uint32_t both;
  std::uint32_t either;
  std::uint32_t unused;
};
static_assert(sizeof(GpuSums) == 16, "std430 layout of compare.comp.glsl's Sums");

// The two unit meshes of RendererOptions::gl_geometry = "meshes", in one vertex array (vec4:
// x, y, z, 0) and one index array: a UV sphere of radius 1 with `segments` segments and
// segments / 2 rings (vertices on the sphere), then a cylinder of radius 1 from z = 0 to z = 1
// with `segments` sides and both caps (the vertex shader scales x, y by the taper at z).
struct UnitMeshes {
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  std::size_t sphere_indices = 0, cylinder_indices = 0;  // cylinder indices follow the sphere's
};

UnitMeshes makeUnitMeshes(int segments) {
  UnitMeshes m;
  const double pi = 3.14159265358979323846;
  auto vertex = [&m](double x, double y, double z) {
    const auto i = static_cast<std::uint32_t>(m.vertices.size() / 4);
    m.vertices.insert(m.vertices.end(),
                      {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), 0.0F});
    return i;
  };
  auto triangle = [&m](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    m.indices.insert(m.indices.end(), {a, b, c});
  };
  const auto S = static_cast<std::uint32_t>(segments);
  const std::uint32_t rings = std::max<std::uint32_t>(2, S / 2);
  const std::uint32_t north = vertex(0, 0, 1);
  for (std::uint32_t r = 1; r < rings; ++r) {
    const double theta = pi * r / rings;
    for (std::uint32_t k = 0; k < S; ++k) {
      const double phi = 2 * pi * k / S;
      vertex(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
    }
  }
  const std::uint32_t south = vertex(0, 0, -1);
  auto ring = [&](std::uint32_t r, std::uint32_t k) { return north + 1 + (r - 1) * S + k % S; };
  for (std::uint32_t k = 0; k < S; ++k) {
    triangle(north, ring(1, k), ring(1, k + 1));
    for (std::uint32_t r = 1; r + 1 < rings; ++r) {
      triangle(ring(r, k), ring(r + 1, k), ring(r + 1, k + 1));
      triangle(ring(r, k), ring(r + 1, k + 1), ring(r, k + 1));
    }
    triangle(south, ring(rings - 1, k + 1), ring(rings - 1, k));
  }
  m.sphere_indices = m.indices.size();
  const std::uint32_t c0 = vertex(0, 0, 0), c1 = vertex(0, 0, 1);
  const std::uint32_t first = c1 + 1;  // S vertices at z = 0, then S at z = 1
  for (std::uint32_t k = 0; k < S; ++k) {
    const double phi = 2 * pi * k / S;
    vertex(std::cos(phi), std::sin(phi), 0);
  }
  for (std::uint32_t k = 0; k < S; ++k) {
    const double phi = 2 * pi * k / S;
    vertex(std::cos(phi), std::sin(phi), 1);
  }
  for (std::uint32_t k = 0; k < S; ++k) {
    const std::uint32_t a = first + k, b = first + (k + 1) % S;
    triangle(a, b, b + S);
    triangle(a, b + S, a + S);
    triangle(c0, b, a);
    triangle(c1, a + S, b + S);
  }
  m.cylinder_indices = m.indices.size() - m.sphere_indices;
  return m;
}

bool isSoftwareRenderer(const std::string& renderer) {
  for (const char* name : {"llvmpipe", "softpipe", "swrast", "SWR", "Software Rasterizer"}) {
    if (renderer.find(name) != std::string::npos) return true;
  }
  return false;
}

std::string glString(GLenum name) {
  const GLubyte* s = api().GetString(name);
  return s != nullptr ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
}

// A colour + depth render target of one size.
struct Target {
  Object color, depth, fbo;
  glm::ivec2 size{0, 0};
};

// The grid of tiles of one pass.
struct PassLayout {
  glm::ivec2 tile{0, 0};  // tile size (the observation's)
  int columns = 0, rows = 0;
  int hypotheses = 0;  // tiles per pass
  glm::ivec2 target() const { return tile * glm::ivec2(columns, rows); }
};

// The uniforms the two draw programs share (the impostors' and the meshes'): where the pass'
// tiles lie and how many instances each hypothesis has. uCamera's type differs (dvec4 for the
// impostors' double-precision set-up, vec4 for the meshes), so each draw sets it itself.
struct TileUniforms {
  GLint camera = -1, tile = -1, per = -1, columns = -1, target = -1;
  TileUniforms() = default;
  explicit TileUniforms(const Object& program)
      : camera(uniformLocation(program, "uCamera")),
        tile(uniformLocation(program, "uTileSize")),
        per(uniformLocation(program, "uPerHypothesis")),
        columns(uniformLocation(program, "uColumns")),
        target(uniformLocation(program, "uTargetSize")) {}
  // Sets all but uCamera on the program in use.
  void set(const PassLayout& layout, glm::ivec2 target_size, std::size_t per_hypothesis) const {
    const Api& gl = api();
    gl.Uniform2i(tile, layout.tile.x, layout.tile.y);
    gl.Uniform1i(per, static_cast<GLint>(std::max<std::size_t>(per_hypothesis, 1)));
    gl.Uniform1i(columns, layout.columns);
    gl.Uniform2f(target, static_cast<float>(target_size.x), static_cast<float>(target_size.y));
  }
};

class GlRenderer final : public Renderer {
 public:
  explicit GlRenderer(const RendererOptions& options)
      : Renderer(RendererBackend::kGl),
        per_pass_requested_(options.gl_hypotheses_per_pass),
        meshes_(options.gl_geometry == GlGeometry::kMeshes),
        mesh_segments_(options.gl_mesh_segments) {
    ScopedCurrent current(context_);
    try {
      build();
    } catch (...) {
      res_.reset();  // delete what was built while the context is still current
      throw;
    }
  }

  ~GlRenderer() override {
    // Objects are deleted with the context current. Should EGL refuse to bind it, deleting the
    // names would hit whatever context is current instead, so the (small) host struct is let go
    // without deleting them: destroying the context frees them.
    try {
      ScopedCurrent current(context_);
      res_.reset();
    } catch (const RuntimeError&) {
      static_cast<void>(res_.release());
    }
  }

  bool hardware() const { return hardware_; }

 private:
  std::string doInfo() const override { return info_; }

  void doSetObservation(const ObservationTile& tile, const CompareThresholds& thresholds) override {
    ScopedCurrent current(context_);  // first: a refused binding must leave the state as it was
    obs_.assign(tile, thresholds, 0);
    const Api& gl = api();
    const glm::ivec2 size(obs_.camera.width, obs_.camera.height);
    if (size != observation_size_) {
      res_->observation = makeTexture(GL_RG32F, size.x, size.y);
      observation_size_ = size;
      layoutPass(size);
    }
    const std::size_t n = obs_.depth.size();
    staging_.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      staging_[2 * i] = obs_.depth[i];
      staging_[2 * i + 1] = obs_.skin[i];
    }
    gl.BindTexture(GL_TEXTURE_2D, res_->observation.id());
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, size.x, size.y, GL_RG, GL_FLOAT, staging_.data());
    gl.BindTexture(GL_TEXTURE_2D, 0);
    checkErrors("uploading the observation tile");
  }

  // What is particular to GL: the instances of one pass must fit one draw.
  void doScore(const PrimitiveInstance* prims, std::size_t per_hypothesis, std::size_t count,
               HypothesisSums* out) override {
    const std::size_t total = per_hypothesis * count;
    if (per_hypothesis * static_cast<std::size_t>(layout_.hypotheses) > kMaxInstancesPerDraw) {
      throw InvalidArgument("Renderer::score: " + std::to_string(per_hypothesis) +
                            " primitives per hypothesis exceed what one GL pass of " +
                            std::to_string(layout_.hypotheses) + " hypotheses can draw");
    }

    ScopedCurrent current(context_);
    const Api& gl = api();
    ensureSumsCapacity(count);
    const auto per_pass = static_cast<std::size_t>(layout_.hypotheses);
    for (std::size_t first = 0; first < count; first += per_pass) {
      const std::size_t n = std::min(per_pass, count - first);
      const std::size_t instances = n * per_hypothesis;
      const PrimitiveInstance* pass = prims + first * per_hypothesis;
      if (instances > 0) upload(pass, instances);
      draw(res_->atlas, obs_.camera, layout_, per_hypothesis, pass, instances);
      compare(first, n);
    }
    gl.MemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    readback_.resize(count);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, res_->sums.id());
    gl.GetBufferSubData(GL_SHADER_STORAGE_BUFFER, 0,
                        static_cast<GLsizeiptr>(count * sizeof(GpuSums)), readback_.data());
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    checkErrors("scoring a batch of hypotheses");
    for (std::size_t h = 0; h < count; ++h) {
      out[h].depth_difference = static_cast<double>(readback_[h].depth);
      out[h].skin_and_match = static_cast<std::int64_t>(readback_[h].both);
      out[h].skin_or_match = static_cast<std::int64_t>(readback_[h].either);
    }
    stats_.hypotheses += static_cast<std::int64_t>(count);
    stats_.primitives += static_cast<std::int64_t>(total);
    stats_.compared_pixels += static_cast<std::int64_t>(count) * layout_.tile.x *
                              static_cast<std::int64_t>(layout_.tile.y);
  }

  RendererBinding doBindThread() override {
    return RendererBinding(std::make_unique<Binding>(context_));
  }

  RendererStats doStats() const override { return stats_; }
  void doResetStats() override { stats_ = {}; }

  void doRenderDepth(const CameraIntrinsics& camera, const PrimitiveInstance* prims,
                     std::size_t count, float* depth_out) override {
    if (count > kMaxInstancesPerDraw) {
      throw InvalidArgument("Renderer::renderDepth: count " + std::to_string(count) +
                            " exceeds the GL backend's " + std::to_string(kMaxInstancesPerDraw) +
                            " instances per draw");
    }
    if (camera.width > max_target_size_ || camera.height > max_target_size_) {
      throw RuntimeError("GL renderer: renderDepth at " + std::to_string(camera.width) + "x" +
                         std::to_string(camera.height) + " exceeds this GPU's largest render " +
                         "target (" + std::to_string(max_target_size_) + " pixels a side)");
    }
    ScopedCurrent current(context_);
    const Api& gl = api();
    const glm::ivec2 size(camera.width, camera.height);
    if (res_->image.size != size) res_->image = makeTarget(size, "renderDepth");
    if (count > 0) upload(prims, count);
    PassLayout one;
    one.tile = size;
    one.columns = one.rows = one.hypotheses = 1;
    draw(res_->image, camera, one, count, prims, count);
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    gl.ReadPixels(0, 0, size.x, size.y, GL_RED, GL_FLOAT, depth_out);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    checkErrors("renderDepth");
  }

  // The context current on the binding thread; ScopedCurrent restores what was current before.
  struct Binding final : RendererBinding::State {
    explicit Binding(const Context& context) : current(context) {}
    ScopedCurrent current;
  };

  // More instances than this in one draw would overflow the shader's 32-bit word indices.
  static constexpr std::size_t kMaxInstancesPerDraw = (std::size_t{1} << 31) / 17 - 1;

  struct Resources {
    Object draw_program, compare_program, vao, instances, sums, observation;
    // gl_geometry = "meshes": unit meshes, their index buffer (bound in mesh_vao) and the
    // per-pass lists of instance indices by type.
    Object mesh_vao, mesh_vertices, mesh_indices, lists;
    std::size_t sphere_indices = 0, cylinder_indices = 0;
    GLint m_base = -1;
    Target atlas, image;
    // Uniform locations of the draw program (the impostors' or the meshes': only the one in
    // use is built), then of the compare program.
    TileUniforms draw_tile;
    GLint c_tile = -1, c_columns = -1, c_first = -1, c_dm = -1, c_dM = -1;
    std::size_t sums_capacity = 0;  // hypotheses
  };

  void build() {
    const Api& gl = api();
    GLint major = 0, minor = 0;
    gl.GetIntegerv(GL_MAJOR_VERSION, &major);
    gl.GetIntegerv(GL_MINOR_VERSION, &minor);
    const std::string vendor = glString(GL_VENDOR), renderer = glString(GL_RENDERER),
                      version = glString(GL_VERSION);
    if (major < 4 || (major == 4 && minor < 3)) {
      throw RuntimeError("GL renderer: " + context_.source() + " gave OpenGL " + version + " (" +
                         renderer + "); the GL backend needs 4.3 core (compute shaders)");
    }
#ifndef NDEBUG
    installDebugOutput();
#endif
    GLint max_texture = 0, max_viewport[2] = {0, 0};
    gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture);
    gl.GetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
    max_target_size_ = std::min({max_texture, max_viewport[0], max_viewport[1]});

    res_ = std::make_unique<Resources>();
    Resources& r = *res_;
    r.draw_program =
        meshes_
            ? buildProgram({{GL_VERTEX_SHADER, shaders::mesh_vert, "mesh.vert.glsl"},
                            {GL_FRAGMENT_SHADER, shaders::mesh_frag, "mesh.frag.glsl"}},
                           "mesh")
            : buildProgram({{GL_VERTEX_SHADER, shaders::primitive_vert, "primitive.vert.glsl"},
                            {GL_FRAGMENT_SHADER, shaders::primitive_frag, "primitive.frag.glsl"}},
                           "impostor");
    r.compare_program =
        buildProgram({{GL_COMPUTE_SHADER, shaders::compare_comp, "compare.comp.glsl"}}, "compare");
    r.draw_tile = TileUniforms(r.draw_program);
    r.c_tile = uniformLocation(r.compare_program, "uTileSize");
    r.c_columns = uniformLocation(r.compare_program, "uColumns");
    r.c_first = uniformLocation(r.compare_program, "uFirstResult");
    r.c_dm = uniformLocation(r.compare_program, "uDm");
    r.c_dM = uniformLocation(r.compare_program, "uDM");
    if (meshes_) buildMeshes(r);
    r.vao = Object(Kind::kVertexArray);  // core profile draws need one, even without attributes
    r.instances = Object(Kind::kBuffer);
    r.sums = Object(Kind::kBuffer);
    checkErrors("creating the GL renderer's objects");

    hardware_ = !context_.softwareDevice() && !isSoftwareRenderer(renderer);
    std::ostringstream s;
    s << "gl: ";
    if (meshes_) {
      s << "instanced meshes (" << mesh_segments_ << " segments), ";
    } else {
      s << "ray-cast impostors, ";
    }
    s << renderer << " (" << vendor << ", OpenGL " << version << "), "
      << (hardware_ ? "hardware GPU" : "software rasterizer") << " via " << context_.source()
      << ", up to " << per_pass_requested_ << " hypotheses per pass";
    info_ = s.str();
  }

  // The unit meshes and their buffers (gl_geometry = "meshes").
  void buildMeshes(Resources& r) const {
    const Api& gl = api();
    r.m_base = uniformLocation(r.draw_program, "uListBase");
    const UnitMeshes m = makeUnitMeshes(mesh_segments_);
    r.sphere_indices = m.sphere_indices;
    r.cylinder_indices = m.cylinder_indices;
    r.mesh_vertices = Object(Kind::kBuffer);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, r.mesh_vertices.id());
    gl.BufferData(GL_SHADER_STORAGE_BUFFER,
                  static_cast<GLsizeiptr>(m.vertices.size() * sizeof(float)), m.vertices.data(),
                  GL_STATIC_DRAW);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    r.mesh_vao = Object(Kind::kVertexArray);
    r.mesh_indices = Object(Kind::kBuffer);
    gl.BindVertexArray(r.mesh_vao.id());
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, r.mesh_indices.id());
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER,
                  static_cast<GLsizeiptr>(m.indices.size() * sizeof(std::uint32_t)),
                  m.indices.data(), GL_STATIC_DRAW);
    gl.BindVertexArray(0);  // the vertex array keeps the index buffer bound
    r.lists = Object(Kind::kBuffer);
    checkErrors("creating the unit meshes");
  }

  // Lays out the tiles of a pass for tiles of `tile` pixels: as square a grid as fits the
  // largest render target.
  void layoutPass(glm::ivec2 tile) {
    const int fit_x = std::max(1, max_target_size_ / tile.x);
    const int fit_y = std::max(1, max_target_size_ / tile.y);
    if (tile.x > max_target_size_ || tile.y > max_target_size_) {
      throw RuntimeError("GL renderer: a " + std::to_string(tile.x) + "x" + std::to_string(tile.y) +
                         " tile exceeds this GPU's largest render " + "target (" +
                         std::to_string(max_target_size_) + " pixels a side)");
    }
    PassLayout l;
    l.tile = tile;
    l.hypotheses = std::min(per_pass_requested_, fit_x * fit_y);
    l.columns = std::min(fit_x, static_cast<int>(std::ceil(std::sqrt(l.hypotheses))));
    l.rows = (l.hypotheses + l.columns - 1) / l.columns;
    layout_ = l;
    res_->atlas = makeTarget(l.target(), "tile grid");
  }

  static Target makeTarget(glm::ivec2 size, const char* what) {
    Target t;
    t.color = makeTexture(GL_R32F, size.x, size.y);
    t.depth = makeTexture(GL_DEPTH_COMPONENT32F, size.x, size.y);
    t.fbo = makeFramebuffer(t.color, t.depth, what);
    t.size = size;
    api().BindFramebuffer(GL_FRAMEBUFFER, 0);
    return t;
  }

  void ensureSumsCapacity(std::size_t count) {
    if (res_->sums_capacity >= count) return;
    const Api& gl = api();
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, res_->sums.id());
    gl.BufferData(GL_SHADER_STORAGE_BUFFER, static_cast<GLsizeiptr>(count * sizeof(GpuSums)),
                  nullptr, GL_DYNAMIC_READ);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    checkErrors("allocating the sums buffer");
    res_->sums_capacity = count;
  }

  // Uploads instances to the instance buffer, orphaning its previous storage first so the
  // driver never waits for (or faults on) a draw still reading it.
  void upload(const PrimitiveInstance* prims, std::size_t count) {
    const Api& gl = api();
    const auto bytes = static_cast<GLsizeiptr>(count * sizeof(PrimitiveInstance));
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, res_->instances.id());
    gl.BufferData(GL_SHADER_STORAGE_BUFFER, bytes, nullptr, GL_STREAM_DRAW);
    gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0, bytes, prims);
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
  }

  // Clears `target` and draws `instances` uploaded instances, `per_hypothesis` consecutive ones
  // per tile of `layout`, with `camera` as every tile's camera.
  void draw(const Target& target, const CameraIntrinsics& camera, const PassLayout& layout,
            std::size_t per_hypothesis, const PrimitiveInstance* prims, std::size_t instances) {
    const Api& gl = api();
    const Resources& r = *res_;
    gl.BindFramebuffer(GL_FRAMEBUFFER, target.fbo.id());
    gl.Viewport(0, 0, target.size.x, target.size.y);
    const float no_surface = 0.0F, far_depth = 1.0F;
    gl.ClearBufferfv(GL_COLOR, 0, &no_surface);
    gl.ClearBufferfv(GL_DEPTH, 0, &far_depth);
    if (instances > 0 && meshes_) {
      drawMeshes(camera, layout, target, per_hypothesis, prims, instances);
    } else if (instances > 0) {
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthFunc(GL_LESS);
      gl.UseProgram(r.draw_program.id());
      const glm::dvec4 cam(camera.fx, camera.fy, camera.cx, camera.cy);
      gl.Uniform4dv(r.draw_tile.camera, 1, glm::value_ptr(cam));
      r.draw_tile.set(layout, target.size, per_hypothesis);
      gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r.instances.id());
      gl.BindVertexArray(r.vao.id());
      gl.DrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(instances));
      gl.BindVertexArray(0);
      gl.UseProgram(0);
      gl.Disable(GL_DEPTH_TEST);
    }
    checkErrors("drawing the primitives");
  }

  // The mesh path of draw(): one instanced draw of the unit sphere for the pass' ellipsoids and
  // one of the unit cylinder for its cylinders, each instance clipped to its tile.
  void drawMeshes(const CameraIntrinsics& camera, const PassLayout& layout, const Target& target,
                  std::size_t per_hypothesis, const PrimitiveInstance* prims,
                  std::size_t instances) {
    const Api& gl = api();
    const Resources& r = *res_;
    lists_.clear();
    for (std::size_t i = 0; i < instances; ++i) {
      if (prims[i].type == PrimitiveType::kEllipsoid) lists_.push_back(static_cast<GLuint>(i));
    }
    const std::size_t ellipsoids = lists_.size();
    for (std::size_t i = 0; i < instances; ++i) {
      if (prims[i].type != PrimitiveType::kEllipsoid) lists_.push_back(static_cast<GLuint>(i));
    }
    const std::size_t cylinders = lists_.size() - ellipsoids;
    const auto bytes = static_cast<GLsizeiptr>(lists_.size() * sizeof(GLuint));
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, r.lists.id());
    gl.BufferData(GL_SHADER_STORAGE_BUFFER, bytes, nullptr, GL_STREAM_DRAW);  // orphan
    gl.BufferSubData(GL_SHADER_STORAGE_BUFFER, 0, bytes, lists_.data());
    gl.BindBuffer(GL_SHADER_STORAGE_BUFFER, 0);

    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    for (GLenum plane = 0; plane < 4; ++plane) gl.Enable(GL_CLIP_DISTANCE0 + plane);
    gl.UseProgram(r.draw_program.id());
    gl.Uniform4f(r.draw_tile.camera, static_cast<float>(camera.fx), static_cast<float>(camera.fy),
                 static_cast<float>(camera.cx), static_cast<float>(camera.cy));
    r.draw_tile.set(layout, target.size, per_hypothesis);
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, r.instances.id());
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 2, r.lists.id());
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 3, r.mesh_vertices.id());
    gl.BindVertexArray(r.mesh_vao.id());
    if (ellipsoids > 0) {
      gl.Uniform1i(r.m_base, 0);
      gl.DrawElementsInstanced(GL_TRIANGLES, static_cast<GLsizei>(r.sphere_indices),
                               GL_UNSIGNED_INT, nullptr, static_cast<GLsizei>(ellipsoids));
    }
    if (cylinders > 0) {
      gl.Uniform1i(r.m_base, static_cast<GLint>(ellipsoids));
      gl.DrawElementsInstanced(
          GL_TRIANGLES, static_cast<GLsizei>(r.cylinder_indices), GL_UNSIGNED_INT,
          reinterpret_cast<const void*>(r.sphere_indices * sizeof(std::uint32_t)),
          static_cast<GLsizei>(cylinders));
    }
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    for (GLenum plane = 0; plane < 4; ++plane) gl.Disable(GL_CLIP_DISTANCE0 + plane);
    gl.Disable(GL_DEPTH_TEST);
  }

  // Compares the first `n` tiles of the grid with the observation into sums[first ..).
  void compare(std::size_t first, std::size_t n) {
    const Api& gl = api();
    const Resources& r = *res_;
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);  // the tiles are read as a texture now
    gl.UseProgram(r.compare_program.id());
    gl.Uniform2i(r.c_tile, layout_.tile.x, layout_.tile.y);
    gl.Uniform1i(r.c_columns, layout_.columns);
    gl.Uniform1i(r.c_first, static_cast<GLint>(first));
    gl.Uniform1f(r.c_dm, obs_.thresholds.d_m);
    gl.Uniform1f(r.c_dM, obs_.thresholds.d_M);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, r.atlas.color.id());
    gl.ActiveTexture(GL_TEXTURE1);
    gl.BindTexture(GL_TEXTURE_2D, r.observation.id());
    gl.BindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, r.sums.id());
    gl.DispatchCompute(static_cast<GLuint>(n), 1, 1);
    gl.BindTexture(GL_TEXTURE_2D, 0);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.BindTexture(GL_TEXTURE_2D, 0);
    gl.UseProgram(0);
    checkErrors("comparing the tiles with the observation");
  }

  Context context_;
  std::unique_ptr<Resources> res_;
  int per_pass_requested_;
  bool meshes_;
  int mesh_segments_;
  int max_target_size_ = 0;
  bool hardware_ = false;
  std::string info_;
  render::PaddedObservation obs_;
  glm::ivec2 observation_size_{0, 0};
  PassLayout layout_;
  std::vector<float> staging_;
  std::vector<GpuSums> readback_;
  std::vector<GLuint> lists_;  // instance indices by type (mesh path)
  RendererStats stats_;
};

}  // namespace

std::unique_ptr<Renderer> createGlRenderer(const RendererOptions& options) {
  return std::make_unique<GlRenderer>(options);
}

AutoChoice createGlRendererIfHardware(const RendererOptions& options) {
  const HardwareProbe probe = probeHardwareDevice();
  if (!probe.hardware_device) return {nullptr, probe.reason};
  try {
    auto r = std::make_unique<GlRenderer>(options);
    if (!r->hardware())
      return {nullptr, "the GL renderer is a software rasterizer (" + r->info() + ")"};
    return {std::move(r), probe.reason};
  } catch (const RuntimeError& e) {
    return {nullptr, std::string("the GL backend failed: ") + e.what()};
  }
}

}  // namespace handtrack::gl
