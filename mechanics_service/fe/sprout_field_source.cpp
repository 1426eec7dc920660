#include "mechanics_service/fe/sprout_field_source.hpp"

namespace angio::mechanics {

namespace {
class SproutFieldSource final : public ActiveStressSource {
 public:
  SproutFieldSource(const std::vector<Sprout>& s, const SproutStressParameters& p)
      : sprouts_(s), parameters_(p), field_(s, p) {}
  void evaluate(const std::vector<Vec3>& points, bool with_gradient,
                std::vector<StressSample>& out) const override {
    field_.evaluate(points, with_gradient, out);
  }
  // The near part is an exact, tapered sum in its own finer index (cells of half the radius, so
  // a point touches few sources outside its ball). With a cutoff no longer than the radius the
  // whole field is "near" and the remainder is zero.
  std::unique_ptr<ActiveStressSource> near_part(double radius, double taper) const override {
    if (parameters_.cutoff_radius > 0 && parameters_.cutoff_radius <= radius)
      return std::make_unique<SproutFieldSource>(sprouts_, parameters_);
    SproutStressParameters p = parameters_;
    p.far_field = false;
    p.cutoff_radius = radius;
    p.cutoff_taper = taper;
    p.cell_size = radius / 2;
    return std::make_unique<SproutFieldSource>(sprouts_, p);
  }

 private:
  std::vector<Sprout> sprouts_;
  SproutStressParameters parameters_;
  SproutStressField field_;
};
}  // namespace

ActiveStressFactory sprout_field_factory() {
  return [](const std::vector<Sprout>& s, const SproutStressParameters& p) -> std::unique_ptr<ActiveStressSource> {
    return std::make_unique<SproutFieldSource>(s, p);
  };
}

}  // namespace angio::mechanics
