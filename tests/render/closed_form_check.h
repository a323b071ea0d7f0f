#pragma once
// Checks a rendered image against a closed-form case (closed_form_cases.h): the test's
// geometry is unambiguous, the project's rays are the hand-written ones, the sample count and
// every channel of every pixel are the worked-out ones.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "host/render/frame_setup.h"
#include "host/render/image.h"
#include "tests/render/closed_form_cases.h"

namespace bc::test::oracle {

inline FrameSetup frame_of(const Case& c) {
  // The volume's own default window where the scene sets none (contract §1).
  return FrameSetup(c.scene, c.volume->info(), c.volume->default_window());
}

inline void expect_image(const Case& c, const Image& image, std::uint64_t samples, const char* renderer) {
  SCOPED_TRACE(std::string(renderer) + ", case " + c.name);
  ASSERT_TRUE(c.exact || c.margin > 1e-6)
      << "test geometry: a sample lies " << c.margin << " grid units from a face of D, too close to tell in or out";
  ASSERT_EQ(image.width, c.scene.image.width);
  ASSERT_EQ(image.height, c.scene.image.height);
  ASSERT_EQ(c.expected.size(), std::size_t(image.width) * image.height);
  EXPECT_GT(c.samples, 0u);
  // The camera (contract §3) gives the hand-written rays: exactly where the case says so.
  const FrameSetup frame = frame_of(c);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Ray r = frame.rays.ray(x, y);
      const HandRay& h = c.rays[std::size_t(y) * image.width + x];
      const double tol = c.exact ? 0.0 : 1e-12;
      for (int a = 0; a < 3; ++a) {
        EXPECT_NEAR(r.origin[a], h.o[a], tol) << "pixel " << x << "," << y << " ray origin axis " << a;
        EXPECT_NEAR(r.direction[a], h.d[a], 1e-12) << "pixel " << x << "," << y << " ray direction axis " << a;
      }
    }
  EXPECT_EQ(samples, c.samples) << "samples in D (contract §4)";
  double worst = 0;
  int wx = 0, wy = 0, wc = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int ch = 0; ch < 4; ++ch) {
        const double e =
            std::abs(double(image.pixel(x, y)[ch]) - c.expected[std::size_t(y) * image.width + x][std::size_t(ch)]);
        if (!(e <= worst)) worst = e, wx = x, wy = y, wc = ch;
      }
  EXPECT_LE(worst, c.tolerance) << "worst at pixel " << wx << "," << wy << " channel " << wc << ": got "
                                << image.pixel(wx, wy)[wc] << ", expected "
                                << c.expected[std::size_t(wy) * image.width + wx][std::size_t(wc)];
}

}  // namespace bc::test::oracle
