// Every growth parameter declared in messages.proto reaches the growth library: changing any one
// of them (to another valid value) changes the GrowthParameters the service maps it to.
#include <gtest/gtest.h>

#include "growth_service/growth_service.hpp"
#include "protocol/defaults.hpp"
#include "tests/support/parameter_perturbation.hpp"

namespace v1 = ::angiocosim::v1;

TEST(GrowthParameters, EveryDeclaredFieldIsConsumedByTheMapping) {
  const v1::GrowthConfig config = angio::protocol::default_growth_config();
  const angio::growth::GrowthParameters base = angio::growth::parameters_from_proto(config);
  int checked = 0;
  for (const auto& p : angio::test::perturb_each_parameter(config, "growth")) {
    if (angio::test::owner_of(*v1::GrowthConfig::descriptor(), p.path) == v1::RUN_SETTING) continue;
    ASSERT_NE(p.config, nullptr) << p.path;
    const auto& changed = static_cast<const v1::GrowthConfig&>(*p.config);
    EXPECT_FALSE(angio::growth::parameters_from_proto(changed) == base)
        << p.path << " is declared in messages.proto but parameters_from_proto ignores it";
    ++checked;
  }
  EXPECT_GT(checked, 20);
}
