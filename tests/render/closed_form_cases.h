#pragma once
// Closed-form oracle cases (issue #18): scenes whose expected image and sample count are
// worked out here from contract §1-§5 and the §10 headlight alone, with plain arithmetic. Nothing
// in the expectation comes from the project (no RayGenerator, grid_ray.h, sampling.h,
// shading.h, TransferFunction::evaluate): a mistake shared by the reference, the CPU caster and
// the shader shows here. Every ray is written out by hand; samples are marched here in world
// units (p_k = o + k dt d, k >= 1, in D iff origin <= p_k <= origin + (dims - 1) spacing).
// The scene objects are the project's own only as the renderers' input.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "host/scene/scene.h"
#include "host/volume/memory_volume_source.h"

namespace bc::test::oracle {

using Vec = std::array<double, 3>;
using Rgba = std::array<double, 4>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A ray as written by hand: world origin and unit direction.
struct HandRay {
  Vec o, d;
};

// A two-point transfer function (s = 0 and s = 1), straight colour: linear in between (contract §2).
struct Line {
  Rgba at0, at1;
  Rgba operator()(double s) const {
    Rgba v;
    for (int c = 0; c < 4; ++c) v[c] = at0[c] + s * (at1[c] - at0[c]);
    return v;
  }
  TransferFunction tf() const {
    return TransferFunction({{0, at0[0], at0[1], at0[2], at0[3]}, {1, at1[0], at1[1], at1[2], at1[3]}});
  }
};

// contract §10 headlight for a field of constant world gradient (linear fields: central and
// one-sided differences are then exact everywhere).
struct Light {
  double ambient, diffuse, specular, shininess;
  Vec gradient;
};

struct Case {
  std::string name;
  std::shared_ptr<const VolumeSource> volume;
  Scene scene;
  std::vector<HandRay> rays;   // per pixel, row 0 first
  std::vector<Rgba> expected;  // premultiplied RGBA per pixel, before the background
  std::uint64_t samples = 0;
  // Smallest distance (grid units) of any marched sample to a face of D: the sample count is
  // unambiguous when it is well above rounding, or when `exact` (every position a short
  // binary fraction, samples meant to sit on faces).
  double margin = kInf;
  bool exact = false;
  double tolerance = 1e-5;
};

// gtest names a failing parameter by this.
inline void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

struct Grid {
  std::array<std::int64_t, 3> dims;
  Vec spacing{1, 1, 1};
  Vec origin{0, 0, 0};
};

// The volume holding value(i, j, k) at each grid point, x fastest, stored in `type` (integers
// rounded; the tests choose values the type holds exactly).
inline std::shared_ptr<const VolumeSource> make_volume(const Grid& g, VoxelType type,
                                                       const std::function<double(int, int, int)>& value) {
  VolumeInfo info;
  info.dims = {g.dims[0], g.dims[1], g.dims[2]};
  info.spacing = {g.spacing[0], g.spacing[1], g.spacing[2]};
  info.origin = {g.origin[0], g.origin[1], g.origin[2]};
  info.type = type;
  std::vector<std::byte> bytes(std::size_t(info.point_count()) * voxel_size(type));
  std::size_t n = 0;
  for (int k = 0; k < g.dims[2]; ++k)
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i, ++n) {
        const double v = value(i, j, k);
        auto put = [&](auto x) { std::memcpy(&bytes[n * sizeof x], &x, sizeof x); };
        switch (type) {
          case VoxelType::UInt8:
            put(static_cast<std::uint8_t>(std::lround(v)));
            break;
          case VoxelType::UInt16:
            put(static_cast<std::uint16_t>(std::lround(v)));
            break;
          case VoxelType::Int16:
            put(static_cast<std::int16_t>(std::lround(v)));
            break;
          case VoxelType::Float32:
            put(static_cast<float>(v));
            break;
        }
      }
  return std::make_shared<MemoryVolumeSource>(info, std::move(bytes), "closed-form");
}

// What a ray takes (contract §1-§4, §10), marched here: `field(g)` is the interpolated voxel value
// at grid position g (NaN where the cell has a NaN corner; +-Inf already replaced), [lo, hi]
// the window, exponent = dt / d_ref.
struct March {
  Rgba rgba{0, 0, 0, 0};
  std::uint64_t samples = 0;
  double margin = kInf;
};
inline March march(const HandRay& ray, const Grid& grid, double dt, double exponent, double lo, double hi,
                   const std::function<double(const Vec&)>& field, const Line& tf,
                   const std::optional<Light>& light = std::nullopt) {
  March m;
  // Far enough to leave D from any origin within 1e3 of it.
  double reach = 1e3;
  for (int a = 0; a < 3; ++a) reach += double(grid.dims[a]) * grid.spacing[a];
  const auto last_k = std::int64_t(std::ceil(reach / dt));
  double C[3] = {0, 0, 0}, A = 0;
  for (std::int64_t k = 1; k <= last_k; ++k) {
    const double t = double(k) * dt;
    Vec g;
    double outside = -kInf;  // > 0 outside D, < 0 inside: minus the distance to the nearest face
    for (int a = 0; a < 3; ++a) {
      g[a] = (ray.o[a] + t * ray.d[a] - grid.origin[a]) / grid.spacing[a];
      outside = std::max({outside, -g[a], g[a] - double(grid.dims[a] - 1)});
    }
    m.margin = std::min(m.margin, std::abs(outside));
    if (outside > 0) continue;
    ++m.samples;
    const double f = field(g);
    if (std::isnan(f)) continue;  // contract §1: transparent
    const double s = hi == lo ? (f < lo ? 0.0 : 1.0) : std::clamp((f - lo) / (hi - lo), 0.0, 1.0);
    const Rgba c = tf(s);
    const double alpha = 1 - std::pow(1 - c[3], exponent);  // contract §2
    double x = -1;  // contract §10: x = |n . d|, the sample unshaded when the gradient is 0
    if (light) {
      const Vec& n = light->gradient;
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      if (len > 0) x = std::abs(n[0] * ray.d[0] + n[1] * ray.d[1] + n[2] * ray.d[2]) / len;
    }
    for (int ch = 0; ch < 3; ++ch) {
      const double straight = x < 0 ? c[ch]
                                    : std::min(1.0, c[ch] * (light->ambient + light->diffuse * x) +
                                                        light->specular * std::pow(x, light->shininess));
      C[ch] += (1 - A) * alpha * straight;  // contract §4, front to back
    }
    A += (1 - A) * alpha;
  }
  m.rgba = {C[0], C[1], C[2], A};
  return m;
}

// Fills a case's expectation by marching its hand-written rays.
inline void expect_marched(Case& c, const Grid& grid, double dt, double exponent, double lo, double hi,
                           const std::function<double(const Vec&)>& field, const Line& tf,
                           const std::optional<Light>& light = std::nullopt) {
  for (const HandRay& r : c.rays) {
    const March m = march(r, grid, dt, exponent, lo, hi, field, tf, light);
    c.expected.push_back(m.rgba);
    c.samples += m.samples;
    c.margin = std::min(c.margin, m.margin);
  }
}

// A linear field a.g + b in grid units: its trilinear interpolation is itself (contract §1).
inline std::function<double(const Vec&)> linear(Vec a, double b = 0) {
  return [=](const Vec& g) { return a[0] * g[0] + a[1] * g[1] + a[2] * g[2] + b; };
}

// A field of z only, given per z plane (+-Inf already replaced, NaN kept), interpolated as
// contract §1 says: cell c = min(floor(g), dims - 2), weight g - c, NaN if a corner is NaN.
inline std::function<double(const Vec&)> planes_z(std::vector<double> plane) {
  return [plane](const Vec& g) {
    const auto n = std::int64_t(plane.size());
    const std::int64_t c = std::min<std::int64_t>(std::int64_t(std::floor(g[2])), n - 2);
    const double w = g[2] - double(c);
    const double f0 = plane[std::size_t(c)], f1 = plane[std::size_t(c + 1)];
    if (std::isnan(f0) || std::isnan(f1)) return kNaN;
    return (1 - w) * f0 + w * f1;
  };
}
// The same planes, nearest: the value at index clamp(floor(g + 0.5), 0, dims - 1).
inline std::function<double(const Vec&)> planes_z_nearest(std::vector<double> plane) {
  return [plane](const Vec& g) {
    const auto n = std::int64_t(plane.size());
    return plane[std::size_t(std::clamp<std::int64_t>(std::int64_t(std::floor(g[2] + 0.5)), 0, n - 1))];
  };
}

// Looking down +z with up = (0, -1, 0): right = forward x up = (1, 0, 0), up' = right x forward
// = (0, -1, 0). Pixel (x, y) of W x H: u = (2(x + 0.5)/W - 1) W/H, v = 1 - 2(y + 0.5)/H, origin
// eye + (u h/2, -v h/2, 0) (contract §3).
inline std::vector<HandRay> ortho_down_z(const Vec& eye, double height, int w, int h) {
  std::vector<HandRay> rays;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double u = (2 * (x + 0.5) / w - 1) * w / h, v = 1 - 2 * (y + 0.5) / h;
      rays.push_back({{eye[0] + u * height / 2, eye[1] - v * height / 2, eye[2]}, {0, 0, 1}});
    }
  return rays;
}

inline Scene ortho_scene_down_z(const Vec& eye, double height, int w, int h) {
  Scene s;
  s.camera.projection = Camera::Projection::Orthographic;
  s.camera.eye = {eye[0], eye[1], eye[2]};
  s.camera.target = {eye[0], eye[1], eye[2] + 1};
  s.camera.up = {0, -1, 0};
  s.camera.height = height;
  s.image.width = w;
  s.image.height = h;
  s.render.tau = 1;
  s.render.brick_size = 4;
  s.render.skip_empty = s.render.skip_opaque = false;
  return s;
}

const Line kConstant{{1, 0.5, 0.25, 0.2}, {1, 0.5, 0.25, 0.2}};
const Line kRamp{{0, 1, 0.5, 0.0}, {1, 0, 0.5, 0.8}};

// Constant slabs (contract §2): every sample the same, so A = 1 - (1 - a)^(N dt / d_ref) and
// C = rgb A. Orthographic down +z, 2 x 2 rays at the domain's centre +- half the smaller x/y
// spacing; the eye half a step in front of D, so samples sit at (j + 1/2) dt, j = 0 .. N - 1,
// N = L / dt for a depth L = (nz - 1) sz that dt divides: every sample half a step from a face.
struct Slab {
  const char* name;
  std::int64_t nz;
  Vec spacing, origin;
  VoxelType type;
  double step, reference_distance;
  std::int64_t n;  // samples per ray: L / dt, by hand below
};
inline std::vector<Case> slab_cases() {
  const Slab slabs[] = {
      // L = 16, dt = 1: 16 samples, exponent 1.
      {"SlabUint8Step1", 17, {1, 1, 1}, {0, 0, 0}, VoxelType::UInt8, 1, 1, 16},
      // dt = 0.5: 32 samples, exponent 1/2.
      {"SlabFloat32Step0_5", 17, {1, 1, 1}, {0, 0, 0}, VoxelType::Float32, 0.5, 1, 32},
      // dt = 0.25: 64 samples.
      {"SlabUint16Step0_25", 17, {1, 1, 1}, {0, 0, 0}, VoxelType::UInt16, 0.25, 1, 64},
      // dt = 2: 8 samples, exponent 2.
      {"SlabInt16Step2", 17, {1, 1, 1}, {0, 0, 0}, VoxelType::Int16, 2, 1, 8},
      // L = 15, dt = 0.3: 50 samples.
      {"SlabFloat32Step0_3", 16, {1, 1, 1}, {0, 0, 0}, VoxelType::Float32, 0.3, 1, 50},
      // Spacing (0.5, 0.7, 2): dt = 0.8 * 0.5 = 0.4, L = 8 * 2 = 16: 40 samples; d_ref = 2.5 * 0.5.
      {"SlabAnisotropicFloat32", 9, {0.5, 0.7, 2}, {-5, 3, 1}, VoxelType::Float32, 0.8, 2.5, 40},
      // Spacing (2, 1.5, 0.75): dt = 1.5 * 0.75 = 1.125, L = 12 * 0.75 = 9: 8 samples, exponent 1.5.
      {"SlabAnisotropicUint8Step1_5", 13, {2, 1.5, 0.75}, {0, 0, 0}, VoxelType::UInt8, 1.5, 1, 8},
  };
  std::vector<Case> out;
  for (const Slab& sl : slabs) {
    const Grid grid{{9, 9, sl.nz}, sl.spacing, sl.origin};
    const double min_spacing = std::min({sl.spacing[0], sl.spacing[1], sl.spacing[2]});
    const double dt = sl.step * min_spacing, d_ref = sl.reference_distance * min_spacing;
    const double depth = double(sl.nz - 1) * sl.spacing[2];
    const bool integer = sl.type != VoxelType::Float32;
    const double value = integer ? 100 : 0.5;
    const Vec eye{sl.origin[0] + 4 * sl.spacing[0], sl.origin[1] + 4 * sl.spacing[1], sl.origin[2] - dt / 2};
    const double height = std::min(sl.spacing[0], sl.spacing[1]);
    Case c;
    c.name = sl.name;
    c.volume = make_volume(grid, sl.type, [&](int, int, int) { return value; });
    c.scene = ortho_scene_down_z(eye, height, 2, 2);
    c.scene.window = integer ? std::array<double, 2>{0, 200} : std::array<double, 2>{0, 1};
    c.scene.transfer_function = kConstant.tf();
    c.scene.render.step = sl.step;
    c.scene.render.reference_distance = sl.reference_distance;
    c.rays = ortho_down_z(eye, height, 2, 2);
    // The closed form, from the slab's length L = N dt.
    const double L = double(sl.n) * dt;
    const double A = 1 - std::pow(1 - 0.2, L / d_ref);
    for (int p = 0; p < 4; ++p) c.expected.push_back({1 * A, 0.5 * A, 0.25 * A, A});
    c.samples = 4 * std::uint64_t(sl.n);
    // Self-check of the geometry: the marched rays agree on the count, L is the slab's depth.
    Case marched = c;
    marched.expected.clear();
    marched.samples = 0;
    expect_marched(
        marched, grid, dt, dt / d_ref, 0, 1, [](const Vec&) { return 0.5; }, kConstant);
    c.margin = std::abs(L - depth) < 1e-9 && marched.samples == c.samples ? marched.margin : 0;
    out.push_back(std::move(c));
  }
  return out;
}

inline std::vector<Case> closed_form_cases() {
  std::vector<Case> out = slab_cases();
  const Grid g9{{9, 9, 17}};  // 0..8 x 0..8 x 0..16, bricks of 4: 2 x 2 x 4

  {  // A ramp along z, TF linear in s, looking +z: colours change along the ray, so the order
     // of compositing and every sample's position show. Samples at 0.25 + 0.5 j: 32 a ray.
    Case c;
    c.name = "RampFrontToBackDownZ";
    c.volume = make_volume(g9, VoxelType::Float32, [](int, int, int k) { return k; });
    const Vec eye{4.3, 4.6, -0.25};
    c.scene = ortho_scene_down_z(eye, 1, 2, 2);
    c.scene.window = std::array<double, 2>{0, 16};
    c.scene.transfer_function = kRamp.tf();
    c.scene.render.step = 0.5;
    c.rays = ortho_down_z(eye, 1, 2, 2);
    expect_marched(c, g9, 0.5, 0.5, 0, 16, linear({0, 0, 1}), kRamp);
    out.push_back(std::move(c));
  }
  {  // The same ramp (uint16, 1000 a plane) seen from +z looking down -z, up (0, 1, 0):
     // right = (0,0,-1) x (0,1,0) = (1, 0, 0), up' = (0, 1, 0); origin eye + (u h/2, v h/2, 0).
    Case c;
    c.name = "RampFrontToBackUpZUint16";
    c.volume = make_volume(g9, VoxelType::UInt16, [](int, int, int k) { return 1000 * k; });
    c.scene = ortho_scene_down_z({0, 0, 0}, 1, 2, 2);
    c.scene.camera.eye = {4.3, 4.6, 16.25};
    c.scene.camera.target = {4.3, 4.6, 0};
    c.scene.camera.up = {0, 1, 0};
    c.scene.window = std::array<double, 2>{0, 16000};
    c.scene.transfer_function = kRamp.tf();
    c.scene.render.step = 0.5;
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) c.rays.push_back({{4.3 + (x - 0.5) * 0.5, 4.6 + (0.5 - y) * 0.5, 16.25}, {0, 0, -1}});
    expect_marched(c, g9, 0.5, 0.5, 0, 16000, linear({0, 0, 1000}), kRamp);
    out.push_back(std::move(c));
  }

  // contract §10 on f = 2x + 3y + 6z (world), spacing (0.5, 1, 2): grid values i + 3j + 12k, world
  // gradient (2, 3, 6), |g| = 7. Constant TF colour (1, 0.6, 0.2): c' = min(1, c (0.5 + 0.6 x) +
  // 0.5 x^8), x = 6/7 down z (the red channel clamps at 1) and 2/7 along x.
  const Grid gs{{9, 9, 9}, {0.5, 1, 2}};
  const Line lit{{1, 0.6, 0.2, 0.05}, {1, 0.6, 0.2, 0.05}};
  const Light light{0.5, 0.6, 0.5, 8, {2, 3, 6}};
  auto shaded_scene = [&](Scene s) {
    s.transfer_function = lit.tf();
    s.window = std::array<double, 2>{0, 128};
    s.render.step = 1;  // dt = 0.5 = d_ref: exponent 1
    s.shading.enabled = true;
    s.shading.ambient = light.ambient;
    s.shading.diffuse = light.diffuse;
    s.shading.specular = light.specular;
    s.shading.shininess = light.shininess;
    return s;
  };
  auto shaded_volume = make_volume(gs, VoxelType::Float32, [](int i, int j, int k) { return i + 3 * j + 12 * k; });
  {  // Down z: 32 samples at 0.25 + 0.5 j; every one c' x (1 - 0.95^32) in total.
    Case c;
    c.name = "ShadedLinearRampDownZ";
    c.volume = shaded_volume;
    const Vec eye{2.1, 4.3, -0.25};
    c.scene = shaded_scene(ortho_scene_down_z(eye, 1, 2, 2));
    c.rays = ortho_down_z(eye, 1, 2, 2);
    const double x = 6.0 / 7, A = 1 - std::pow(0.95, 32);
    const double spec = 0.5 * std::pow(x, 8);
    const Rgba px{std::min(1.0, 1 * (0.5 + 0.6 * x) + spec) * A, std::min(1.0, 0.6 * (0.5 + 0.6 * x) + spec) * A,
                  std::min(1.0, 0.2 * (0.5 + 0.6 * x) + spec) * A, A};
    c.expected.assign(4, px);
    c.samples = 4 * 32;
    // The marcher agrees (same count, the same colour by the general path).
    Case m = c;
    m.expected.clear();
    m.samples = 0;
    expect_marched(m, gs, 0.5, 1, 0, 128, linear({1, 3, 12}), lit, light);
    c.margin = m.samples == c.samples && std::abs(m.expected[0][0] - px[0]) < 1e-12 ? m.margin : 0;
    out.push_back(std::move(c));
  }
  {  // Along +x (up (0, 0, 1): right = (0, -1, 0), up' = (0, 0, 1)): x = 2/7; L = 4, 8 samples.
    Case c;
    c.name = "ShadedLinearRampAlongX";
    c.volume = shaded_volume;
    c.scene = shaded_scene(ortho_scene_down_z({0, 0, 0}, 1, 2, 2));
    c.scene.camera.eye = {-0.25, 4.3, 8.6};
    c.scene.camera.target = {1, 4.3, 8.6};
    c.scene.camera.up = {0, 0, 1};
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) c.rays.push_back({{-0.25, 4.3 - (x - 0.5) * 0.5, 8.6 + (0.5 - y) * 0.5}, {1, 0, 0}});
    const double x = 2.0 / 7, A = 1 - std::pow(0.95, 8), spec = 0.5 * std::pow(x, 8);
    const Rgba px{(0.5 + 0.6 * x + spec) * A, (0.6 * (0.5 + 0.6 * x) + spec) * A, (0.2 * (0.5 + 0.6 * x) + spec) * A,
                  A};
    c.expected.assign(4, px);
    c.samples = 4 * 8;
    Case m = c;
    m.expected.clear();
    m.samples = 0;
    expect_marched(m, gs, 0.5, 1, 0, 128, linear({1, 3, 12}), lit, light);
    c.margin = m.samples == c.samples && std::abs(m.expected[0][0] - px[0]) < 1e-12 ? m.margin : 0;
    out.push_back(std::move(c));
  }

  // Rays computed by hand: eye (-4, -4, 4), target (4, 4, 4), up (0, 0, 1) over a 9^3 grid of
  // f = x + 2y + 3z (window [0, 48]): forward = (1, 1, 0)/sqrt2, right = forward x up =
  // (1, -1, 0)/sqrt2, up' = right x forward = (0, 0, 1).
  const Grid g8{{9, 9, 9}};
  const double r2 = std::sqrt(2.0);
  auto hand_scene = [&](Camera::Projection p, int w, int h) {
    Scene s = ortho_scene_down_z({0, 0, 0}, 4, w, h);
    s.camera.projection = p;
    s.camera.eye = {-4, -4, 4};
    s.camera.target = {4, 4, 4};
    s.camera.up = {0, 0, 1};
    s.camera.fov_y = 2 * std::atan(0.25) * 180 / M_PI;  // tan(fov_y / 2) = 1/4
    s.window = std::array<double, 2>{0, 48};
    s.transfer_function = kRamp.tf();
    s.render.step = 0.5;
    return s;
  };
  auto hand_volume = make_volume(g8, VoxelType::Float32, [](int i, int j, int k) { return i + 2 * j + 3 * k; });
  for (const auto& [w, h] : {std::pair{2, 2}, std::pair{4, 2}}) {
    const std::string size = std::to_string(w) + "x" + std::to_string(h);
    {  // Perspective, tan(fov_y / 2) = 1/4: d = normalize(forward + (u right + v up') / 4) =
       // ((1 + u/4)/sqrt2, (1 - u/4)/sqrt2, v/4) / sqrt(1 + (u^2 + v^2)/16); 2x2: u, v = +-1/2;
       // 4x2: u = -3/2, -1/2, 1/2, 3/2 (aspect 2), v = +-1/2.
      Case c;
      c.name = "PerspectiveRaysByHand" + size;
      c.volume = hand_volume;
      c.scene = hand_scene(Camera::Projection::Perspective, w, h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const double u = w == 2 ? x - 0.5 : x - 1.5, v = 0.5 - y, n = std::sqrt(1 + (u * u + v * v) / 16);
          c.rays.push_back({{-4, -4, 4}, {(1 + u / 4) / r2 / n, (1 - u / 4) / r2 / n, v / 4 / n}});
        }
      expect_marched(c, g8, 0.5, 0.5, 0, 48, linear({1, 2, 3}), kRamp);
      out.push_back(std::move(c));
    }
    {  // Orthographic, height 4: origin eye + 2 (u right + v up') = (-4 + sqrt2 u, -4 - sqrt2 u,
       // 4 + 2v), direction forward.
      Case c;
      c.name = "OrthographicRaysByHand" + size;
      c.volume = hand_volume;
      c.scene = hand_scene(Camera::Projection::Orthographic, w, h);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const double u = w == 2 ? x - 0.5 : x - 1.5, v = 0.5 - y;
          c.rays.push_back({{-4 + r2 * u, -4 - r2 * u, 4 + 2 * v}, {1 / r2, 1 / r2, 0}});
        }
      expect_marched(c, g8, 0.5, 0.5, 0, 48, linear({1, 2, 3}), kRamp);
      out.push_back(std::move(c));
    }
  }

  {  // contract §4 ownership, exactly: 4 x 4 rays, height 8, eye (5, 5, -2): origins at x, y in
     // {2, 4, 6, 8}, exactly; 4 is the face between bricks of 4 cells, 8 = dims - 1 the last
     // brick's closed face. Rays (4|8, 4|8) run along brick edges, their samples at z = 4, 8, 12
     // on brick corners. dt = 0.5: z = -2 + k/2, k = 4 .. 36 on z = 0 .. 16, both faces of D
     // included (closed): 33 samples a ray, each owned by exactly one brick.
    Case c;
    c.name = "RaysAlongBrickFacesAndThroughCorners";
    c.volume = make_volume(g9, VoxelType::Float32, [](int, int, int k) { return k; });
    const Vec eye{5, 5, -2};
    c.scene = ortho_scene_down_z(eye, 8, 4, 4);
    c.scene.window = std::array<double, 2>{0, 16};
    c.scene.transfer_function = kRamp.tf();
    c.scene.render.step = 0.5;
    c.rays = ortho_down_z(eye, 8, 4, 4);
    c.exact = true;
    expect_marched(c, g9, 0.5, 0.5, 0, 16, linear({0, 0, 1}), kRamp);
    out.push_back(std::move(c));
  }

  // contract §3-4: the first sample is at t = dt (k >= 1), the origin never sampled, even inside D.
  // Eye (4.3, 4.6, 6) inside, dt = 0.7: orthographic samples at z = 6 + 0.7 k, k = 1 .. 14
  // (15.8; 16.5 is outside); k = 0 would sample z = 6.
  {
    Case c;
    c.name = "FirstSampleAtDtOrthographicEyeInside";
    c.volume = make_volume(g9, VoxelType::Float32, [](int, int, int k) { return k; });
    const Vec eye{4.3, 4.6, 6};
    c.scene = ortho_scene_down_z(eye, 1, 2, 2);
    c.scene.window = std::array<double, 2>{0, 16};
    c.scene.transfer_function = kRamp.tf();
    c.scene.render.step = 0.7;
    c.rays = ortho_down_z(eye, 1, 2, 2);
    expect_marched(c, g9, 0.7, 0.7, 0, 16, linear({0, 0, 1}), kRamp);
    out.push_back(std::move(c));
  }
  {  // Perspective from the same eye, fov 90, down +z with up (0, -1, 0): d = (u, -v, 1) /
     // sqrt(1 + u^2 + v^2) = (x - 1/2, y - 1/2, 1) / sqrt(3/2).
    Case c;
    c.name = "FirstSampleAtDtPerspectiveEyeInside";
    c.volume = make_volume(g9, VoxelType::Float32, [](int, int, int k) { return k; });
    c.scene = ortho_scene_down_z({4.3, 4.6, 6}, 1, 2, 2);
    c.scene.camera.projection = Camera::Projection::Perspective;
    c.scene.camera.fov_y = 90;
    c.scene.window = std::array<double, 2>{0, 16};
    c.scene.transfer_function = kRamp.tf();
    c.scene.render.step = 0.7;
    const double n = std::sqrt(1.5);
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) c.rays.push_back({{4.3, 4.6, 6}, {(x - 0.5) / n, (y - 0.5) / n, 1 / n}});
    expect_marched(c, g9, 0.7, 0.7, 0, 16, linear({0, 0, 1}), kRamp);
    out.push_back(std::move(c));
  }

  // contract §1 NaN and +-Inf: float32 planes f_k = 0.25 + 0.05 k (as float), plane 5 NaN, 10 +Inf,
  // 13 -Inf. The default window is the finite min and max, [f_0, f_16]; +-Inf become hi and lo.
  // Samples at z = 0, 0.5, .., 16 (33 a ray): those at 4 .. 5.5 have a NaN corner (cells 4, 5)
  // and are transparent; nearest: only 4.5 and 5 (index floor(g + 0.5) = 5).
  for (const bool nearest : {false, true}) {
    std::vector<double> stored(17);
    for (int k = 0; k < 17; ++k) stored[std::size_t(k)] = double(float(0.25 + 0.05 * k));
    stored[5] = kNaN;
    stored[10] = kInf;
    stored[13] = -kInf;
    const double lo = double(float(0.25)), hi = double(float(0.25 + 0.05 * 16));
    std::vector<double> replaced = stored;
    replaced[10] = hi;
    replaced[13] = lo;
    const Line tf{{0.2, 1, 0.6, 0.05}, {1, 0, 0.6, 0.5}};
    Case c;
    c.name = nearest ? "NanAndInfinityVoxelsNearest" : "NanAndInfinityVoxels";
    c.volume = make_volume(g9, VoxelType::Float32, [&](int, int, int k) { return stored[std::size_t(k)]; });
    const Vec eye{4.25, 4.75, -0.5};
    c.scene = ortho_scene_down_z(eye, 1, 2, 2);
    c.scene.transfer_function = tf.tf();
    c.scene.render.step = 0.5;
    if (nearest) c.scene.render.interpolation = Interpolation::Nearest;
    c.rays = ortho_down_z(eye, 1, 2, 2);
    c.exact = true;
    expect_marched(c, g9, 0.5, 0.5, lo, hi, nearest ? planes_z_nearest(replaced) : planes_z(replaced), tf);
    out.push_back(std::move(c));
  }

  {  // contract §1 window lo == hi = 8 on f = z: s = 0 below 8, 1 from 8 on (z = 8 itself: f = lo,
     // not below it). Samples at z = 0, 0.5, .., 16: the 17 at z >= 8 are opaque:
     // A = 1 - (1 - 0.4)^(17 / 2), C = (1, 0.5, 0.25) A.
    const Line step_tf{{0, 0, 0, 0}, {1, 0.5, 0.25, 0.4}};
    Case c;
    c.name = "WindowLoEqualsHi";
    c.volume = make_volume(g9, VoxelType::Float32, [](int, int, int k) { return k; });
    const Vec eye{4.25, 4.75, -0.5};
    c.scene = ortho_scene_down_z(eye, 1, 2, 2);
    c.scene.window = std::array<double, 2>{8, 8};
    c.scene.transfer_function = step_tf.tf();
    c.scene.render.step = 0.5;
    c.rays = ortho_down_z(eye, 1, 2, 2);
    c.exact = true;
    const double A = 1 - std::pow(0.6, 17 / 2.0);
    c.expected.assign(4, Rgba{A, 0.5 * A, 0.25 * A, A});
    c.samples = 4 * 33;
    out.push_back(std::move(c));
  }
  {  // A constant volume's default window is [3, 3]: every sample s = 1 (contract §1).
    // 33 samples a ray: A = 1 - 0.6^(33 / 2).
    const Line step_tf{{0, 0, 0, 0}, {1, 0.5, 0.25, 0.4}};
    Case c;
    c.name = "ConstantVolumeDefaultWindowLoEqualsHi";
    c.volume = make_volume(g9, VoxelType::Float32, [](int, int, int) { return 3; });
    const Vec eye{4.25, 4.75, -0.5};
    c.scene = ortho_scene_down_z(eye, 1, 2, 2);
    c.scene.transfer_function = step_tf.tf();
    c.scene.render.step = 0.5;
    c.rays = ortho_down_z(eye, 1, 2, 2);
    c.exact = true;
    const double A = 1 - std::pow(0.6, 33 / 2.0);
    c.expected.assign(4, Rgba{A, 0.5 * A, 0.25 * A, A});
    c.samples = 4 * 33;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace bc::test::oracle
