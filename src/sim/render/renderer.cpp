#include "sim/render/renderer.h"

#include <GL/osmesa.h>
#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

namespace h2rat::sim::render {

struct OffscreenRenderer::Context {
  OSMesaContext gl = nullptr;
  // BGRA, rows top-first (OSMESA_Y_UP = 0). One buffer per pass so that switching between the supersampled
  // colour size and the id size does not reallocate every frame.
  struct Target {
    std::vector<unsigned char> pixels;
    int width = 0, height = 0;
  };
  Target targets[2];
};

namespace {

// linear 0..255 -> sRGB 0..255, applied after averaging the supersampled image (averaging is linear).
cv::Mat srgb_table() {
  cv::Mat lut(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i) {
    const double c = i / 255.0;
    const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    lut.at<unsigned char>(i) = static_cast<unsigned char>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
  }
  return lut;
}

void set_light(GLenum light, const Eigen::Vector3f& direction, const Eigen::Vector3f& color, float specular) {
  const GLfloat position[4] = {direction.x(), direction.y(), direction.z(), 0.0f};  // w = 0: directional
  const GLfloat diffuse[4] = {color.x(), color.y(), color.z(), 1.0f};
  const GLfloat spec[4] = {specular, specular, specular, 1.0f};
  const GLfloat black[4] = {0, 0, 0, 1};
  glEnable(light);
  glLightfv(light, GL_POSITION, position);  // transformed by the current modelview (the view): world frame
  glLightfv(light, GL_DIFFUSE, diffuse);
  glLightfv(light, GL_SPECULAR, spec);
  glLightfv(light, GL_AMBIENT, black);
}

// Opaque shapes nearest first, so that the depth test rejects hidden fragments before they are shaded. The
// order only changes speed: a depth-tested opaque pass gives the same image in any order, except that of two
// surfaces at exactly equal depth the first drawn wins, so ties are broken by the caller's order (stable sort).
std::vector<std::pair<double, const VisualInstance*>> near_first(std::vector<std::pair<double, const VisualInstance*>> v) {
  std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  return v;
}

}  // namespace

OffscreenRenderer::OffscreenRenderer(RenderOptions options) : options_(options), context_(new Context) {
  if (options_.supersample < 1 || options_.supersample > 4) {
    throw std::invalid_argument("renderer supersample must be 1..4");
  }
  setenv("LP_NUM_THREADS", "0", /*overwrite=*/0);
  const int attributes[] = {OSMESA_FORMAT,        OSMESA_BGRA,
                            OSMESA_DEPTH_BITS,    24,
                            OSMESA_STENCIL_BITS,  8,
                            OSMESA_PROFILE,       OSMESA_COMPAT_PROFILE,
                            OSMESA_CONTEXT_MAJOR_VERSION, 2,
                            OSMESA_CONTEXT_MINOR_VERSION, 1,
                            0};
  context_->gl = OSMesaCreateContextAttribs(attributes, nullptr);
  if (context_->gl == nullptr) {
    // Older Mesa without the attribute entry point's profiles.
    context_->gl = OSMesaCreateContextExt(OSMESA_BGRA, 24, 8, 0, nullptr);
  }
  if (context_->gl == nullptr) throw std::runtime_error("OSMesa: cannot create an off-screen GL context");
}

OffscreenRenderer::~OffscreenRenderer() {
  if (context_ && context_->gl) OSMesaDestroyContext(context_->gl);
}

unsigned char* OffscreenRenderer::make_current(int width, int height, int pass) {
  GLint max_w = 0, max_h = 0;
  Context::Target& target = context_->targets[pass];
  if (width != target.width || height != target.height) {
    target.pixels.assign(static_cast<size_t>(width) * height * 4, 0);
    target.width = width, target.height = height;
  }
  if (!OSMesaMakeCurrent(context_->gl, target.pixels.data(), GL_UNSIGNED_BYTE, width, height)) {
    throw std::runtime_error("OSMesa: cannot bind a " + std::to_string(width) + "x" + std::to_string(height) +
                             " buffer");
  }
  OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_w);
  OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_h);
  if (width > max_w || height > max_h) {
    throw std::runtime_error("OSMesa: image " + std::to_string(width) + "x" + std::to_string(height) +
                             " exceeds the maximum " + std::to_string(max_w) + "x" + std::to_string(max_h));
  }
  OSMesaPixelStore(OSMESA_Y_UP, 0);
  glViewport(0, 0, width, height);
  return target.pixels.data();
}

void OffscreenRenderer::load_camera(const Camera& camera, Eigen::Matrix4d& view) {
  glMatrixMode(GL_PROJECTION);
  const Eigen::Matrix4d projection = camera.gl_projection(Camera::kNear, Camera::kFar);
  glLoadMatrixd(projection.data());
  glMatrixMode(GL_MODELVIEW);
  view = camera.gl_view();
  glLoadMatrixd(view.data());
}

void OffscreenRenderer::draw(const VisualInstance& v, const Eigen::Matrix4d& view, bool for_ids) {
  Eigen::Vector3f scale;
  const IndexedMesh& mesh = meshes_.mesh_for(*v.shape, scale);
  Eigen::Matrix4d model = v.pose.matrix().cast<double>();
  model.col(0) *= scale.x(), model.col(1) *= scale.y(), model.col(2) *= scale.z();
  const Eigen::Matrix4d modelview = view * model;
  glLoadMatrixd(modelview.data());
  // Our primitives are closed and wound counter-clockwise, so their back faces can be skipped (half the fill,
  // which is most of the cost in a software rasteriser). Mesh files come from several authors: draw both sides.
  if (v.shape->kind == VisualShape::Kind::mesh || model.determinant() < 0) {
    glDisable(GL_CULL_FACE);
  } else {
    glEnable(GL_CULL_FACE);
  }
  if (for_ids) {
    const unsigned id = static_cast<unsigned>(v.entity_id);
    glColor3ub(static_cast<GLubyte>(id & 0xff), static_cast<GLubyte>((id >> 8) & 0xff), 0);
  } else {
    const Eigen::Vector3f& c = v.shape->color;
    glColor4f(c.x(), c.y(), c.z(), v.shape->alpha);
  }
  glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
  glNormalPointer(GL_FLOAT, 0, mesh.normals.data());
  glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT, mesh.indices.data());
}

void OffscreenRenderer::draw_shadows(const std::vector<VisualInstance>& visuals, const Eigen::Matrix4d& view,
                                     const Lighting& lighting, const Shadows& shadows) {
  const Eigen::Vector3d l = lighting.key_direction.cast<double>().normalized();
  if (l.z() < 0.05) return;  // a grazing or low light: no sensible shadow on a horizontal plane
  std::vector<const VisualInstance*> casters;
  for (const VisualInstance& v : visuals) {
    if (v.shape == nullptr || v.shape->alpha < 1.0f) continue;
    if (std::find(shadows.caster_ids.begin(), shadows.caster_ids.end(), v.entity_id) != shadows.caster_ids.end()) {
      casters.push_back(&v);
    }
  }
  if (casters.empty()) return;
  glDisable(GL_LIGHTING);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  glDepthFunc(GL_LEQUAL);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(-2.0f, -4.0f);  // in front of the coplanar surface it falls on
  glEnable(GL_STENCIL_TEST);
  glDisable(GL_CULL_FACE);        // flattened shapes have no front and back
  glColor4f(0, 0, 0, shadows.darkness);
  for (const ShadowPlane& plane : shadows.planes) {
    glClear(GL_STENCIL_BUFFER_BIT);
    glStencilFunc(GL_EQUAL, 0, 0xff);
    glStencilOp(GL_KEEP, GL_KEEP, GL_INCR);  // darken each pixel once however many casters overlap
    // Clip to the rectangle: four world-space planes, loaded with the view as modelview.
    glLoadMatrixd(view.data());
    const GLdouble clip[4][4] = {{1, 0, 0, -plane.min_xy.x()}, {-1, 0, 0, plane.max_xy.x()},
                                 {0, 1, 0, -plane.min_xy.y()}, {0, -1, 0, plane.max_xy.y()}};
    for (int i = 0; i < 4; ++i) {
      glClipPlane(GL_CLIP_PLANE0 + i, clip[i]);
      glEnable(GL_CLIP_PLANE0 + i);
    }
    // Projection along the light onto z = h: p' = p - (p.z - h) / l.z * l.
    Eigen::Matrix4d flatten = Eigen::Matrix4d::Identity();
    const double h = plane.z + 0.002;  // over thin decals lying on the surface
    flatten(0, 2) = -l.x() / l.z(), flatten(0, 3) = l.x() / l.z() * h;
    flatten(1, 2) = -l.y() / l.z(), flatten(1, 3) = l.y() / l.z() * h;
    flatten(2, 2) = 0.0, flatten(2, 3) = h;
    const Eigen::Matrix4d shadow_view = view * flatten;
    for (const VisualInstance* v : casters) {
      if (v->pose.translation().z() <= plane.z + 0.002) continue;  // below the plane: it casts nothing on it
      Eigen::Vector3f scale;
      const IndexedMesh& mesh = meshes_.mesh_for(*v->shape, scale);
      Eigen::Matrix4d model = v->pose.matrix().cast<double>();
      model.col(0) *= scale.x(), model.col(1) *= scale.y(), model.col(2) *= scale.z();
      const Eigen::Matrix4d modelview = shadow_view * model;
      glLoadMatrixd(modelview.data());
      glVertexPointer(3, GL_FLOAT, 0, mesh.positions.data());
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(mesh.indices.size()), GL_UNSIGNED_INT, mesh.indices.data());
    }
    for (int i = 0; i < 4; ++i) glDisable(GL_CLIP_PLANE0 + i);
  }
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glEnable(GL_LIGHTING);
}

cv::Mat OffscreenRenderer::render_color(const std::vector<VisualInstance>& visuals, const Camera& camera,
                                        const Lighting& lighting, const Shadows* shadows) {
  const int s = options_.supersample;
  const Intrinsics& in = camera.intrinsics();
  const Camera big = camera.resized(in.width * s, in.height * s);
  unsigned char* pixels = make_current(in.width * s, in.height * s, 0);

  glClearColor(lighting.background.x(), lighting.background.y(), lighting.background.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glCullFace(GL_BACK);
  glEnable(GL_NORMALIZE);   // instances are scaled non-uniformly
  glShadeModel(GL_SMOOTH);
  glEnable(GL_LIGHTING);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
  const GLfloat ambient[4] = {lighting.ambient.x(), lighting.ambient.y(), lighting.ambient.z(), 1.0f};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
  glEnable(GL_COLOR_MATERIAL);
  glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
  const GLfloat spec[4] = {1, 1, 1, 1};
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, spec);
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, 32.0f);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);

  Eigen::Matrix4d view;
  load_camera(big, view);
  set_light(GL_LIGHT0, lighting.key_direction, lighting.key_color, lighting.specular);
  set_light(GL_LIGHT1, lighting.fill_direction, lighting.fill_color, 0.0f);

  // Opaque first; then translucent shapes far to near with depth writes off, so water shows its cup behind.
  std::vector<std::pair<double, const VisualInstance*>> opaque, translucent;
  for (const VisualInstance& v : visuals) {
    if (v.shape == nullptr) continue;
    const double eye_z = (view * v.pose.matrix().cast<double>())(2, 3);  // GL eye z: more negative = farther
    (v.shape->alpha < 1.0f ? translucent : opaque).emplace_back(eye_z, &v);
  }
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  for (const auto& item : near_first(opaque)) draw(*item.second, view, false);
  if (shadows != nullptr) {
    glDisableClientState(GL_NORMAL_ARRAY);
    draw_shadows(visuals, view, lighting, *shadows);
    glEnableClientState(GL_NORMAL_ARRAY);
  }
  std::stable_sort(translucent.begin(), translucent.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glDepthMask(GL_FALSE);
  for (const auto& [depth, v] : translucent) draw(*v, view, false);
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  glFinish();

  const cv::Mat bgra(in.height * s, in.width * s, CV_8UC4, pixels);
  cv::Mat bgr, small;
  cv::cvtColor(bgra, bgr, cv::COLOR_BGRA2BGR);
  if (s > 1) {
    cv::resize(bgr, small, cv::Size(in.width, in.height), 0, 0, cv::INTER_AREA);
  } else {
    small = bgr;
  }
  static const cv::Mat lut = srgb_table();
  cv::Mat out;
  cv::LUT(small, lut, out);
  return out;
}

cv::Mat OffscreenRenderer::render_ids(const std::vector<VisualInstance>& visuals, const Camera& camera) {
  const Intrinsics& in = camera.intrinsics();
  const unsigned char* px = make_current(in.width, in.height, 1);
  glClearColor(0, 0, 0, 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthMask(GL_TRUE);
  glCullFace(GL_BACK);
  glDisable(GL_LIGHTING);
  glDisable(GL_BLEND);
  glDisable(GL_DITHER);
  glDisable(GL_COLOR_MATERIAL);
  glShadeModel(GL_FLAT);
  glEnableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_NORMAL_ARRAY);
  Eigen::Matrix4d view;
  load_camera(camera, view);
  std::vector<std::pair<double, const VisualInstance*>> order;
  for (const VisualInstance& v : visuals) {
    if (v.shape == nullptr) continue;
    if (v.entity_id < 0 || v.entity_id > 0xffff) {
      throw std::invalid_argument("entity id " + std::to_string(v.entity_id) + " is outside 0..65535");
    }
    order.emplace_back((view * v.pose.matrix().cast<double>())(2, 3), &v);
  }
  for (const auto& item : near_first(order)) draw(*item.second, view, true);
  glFinish();
  glEnable(GL_DITHER);

  cv::Mat ids(in.height, in.width, CV_16UC1);
  for (int y = 0; y < in.height; ++y) {
    auto* row = ids.ptr<unsigned short>(y);
    for (int x = 0; x < in.width; ++x, px += 4) row[x] = static_cast<unsigned short>(px[2] | (px[1] << 8));
  }
  return ids;
}

cv::Mat colorize_ids(const cv::Mat& ids) {
  if (ids.type() != CV_16UC1) throw std::invalid_argument("colorize_ids wants a CV_16UC1 id buffer");
  cv::Mat out(ids.size(), CV_8UC3);
  for (int y = 0; y < ids.rows; ++y) {
    const auto* in = ids.ptr<unsigned short>(y);
    auto* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < ids.cols; ++x) {
      const unsigned id = in[x];
      if (id == 0) {
        o[x] = {0, 0, 0};
        continue;
      }
      // Golden-angle hues keep neighbouring ids apart; three brightness levels separate ids 137 apart.
      const double hue = std::fmod(id * 137.50776, 360.0) / 60.0;
      const double value = 1.0 - 0.25 * (id % 3);
      const double f = hue - std::floor(hue);
      const double p = 0.25 * value, q = value * (1 - 0.75 * f), t = value * (0.25 + 0.75 * f);
      double r = 0, g = 0, b = 0;
      switch (static_cast<int>(hue) % 6) {
        case 0: r = value, g = t, b = p; break;
        case 1: r = q, g = value, b = p; break;
        case 2: r = p, g = value, b = t; break;
        case 3: r = p, g = q, b = value; break;
        case 4: r = t, g = p, b = value; break;
        default: r = value, g = p, b = q; break;
      }
      o[x] = cv::Vec3b(static_cast<unsigned char>(b * 255), static_cast<unsigned char>(g * 255),
                       static_cast<unsigned char>(r * 255));
    }
  }
  return out;
}

}  // namespace h2rat::sim::render
