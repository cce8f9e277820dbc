#include <relsafe/core/conditions.hpp>
#include <relsafe/core/safety_filter.hpp>
#include <relsafe/version.hpp>

#include <cstdio>

int main() {
  relsafe::FilterConfig cfg;
  cfg.family = relsafe::Family::prop2;
  cfg.params = {0.5, 0.5, 0.5, 0.3, 0.7072, 0.5, 0.1, 0.0, 16.0, 0.125, 0.02};
  const auto out = relsafe::filter_velocity(cfg, relsafe::Vec2(0.0, 0.5), relsafe::Vec2(0.0, 1.5), 1.5,
                                            relsafe::Mat2::Identity() * 0.01);
  std::printf("relsafe %s: v = [%g, %g], feasible %d\n", relsafe::kVersion, out.v.x(), out.v.y(), out.feasible);
  return out.constraint_value <= 1e-12 ? 0 : 1;
}
