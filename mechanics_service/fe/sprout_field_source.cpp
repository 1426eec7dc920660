#include "mechanics_service/fe/sprout_field_source.hpp"

namespace angio::mechanics {

namespace {
class SproutFieldSource final : public ActiveStressSource {
 public:
  SproutFieldSource(const std::vector<Sprout>& s, const SproutStressParameters& p) : field_(s, p) {}
  void evaluate(const std::vector<Vec3>& points, bool with_gradient,
                std::vector<StressSample>& out) const override {
    field_.evaluate(points, with_gradient, out);
  }

 private:
  SproutStressField field_;
};
}  // namespace

ActiveStressFactory sprout_field_factory() {
  return [](const std::vector<Sprout>& s, const SproutStressParameters& p) -> std::unique_ptr<ActiveStressSource> {
    return std::make_unique<SproutFieldSource>(s, p);
  };
}

}  // namespace angio::mechanics
