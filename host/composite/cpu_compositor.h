#pragma once
#include "host/composite/compositor.h"

namespace bc {

class CpuCompositor final : public Compositor {
 public:
  void begin(int width, int height) override;
  void composite(const TileView& tile) override;
  void read_alpha(const TileRect& rect, std::span<float> alpha) override;
  Image finish() override;
  std::string name() const override { return "cpu"; }

 private:
  Image image_;
};

}  // namespace bc
