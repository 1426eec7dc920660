// Every mechanics parameter declared in messages.proto reaches the backend: changing any one of
// them (to another valid value) changes the MechanicsParameters the service maps it to; and so
// does every property the built-in backends declare (FiniteStrainProperties).
#include <google/protobuf/descriptor.h>
#include <gtest/gtest.h>

#include "mechanics_service/service/mechanics_config.hpp"
#include "protocol/backend_properties.hpp"
#include "protocol/defaults.hpp"
#include "tests/support/parameter_perturbation.hpp"

namespace v1 = ::angiocosim::v1;
using angio::mechanics::parameters_from_proto;

namespace {
v1::MechanicsConfig with_resolved_properties(v1::MechanicsConfig c) {
  for (auto& p : angio::protocol::properties_of(angio::protocol::with_defaults<v1::FiniteStrainProperties>()))
    *c.add_backend_properties() = p;
  return c;
}
}  // namespace

TEST(MechanicsParameters, EveryDeclaredFieldIsConsumedByTheMapping) {
  const v1::MechanicsConfig config = with_resolved_properties(angio::protocol::default_mechanics_config());
  const auto base = parameters_from_proto(config);
  int checked = 0;
  for (const auto& p : angio::test::perturb_each_parameter(config, "mechanics")) {
    if (angio::test::owner_of(*v1::MechanicsConfig::descriptor(), p.path) == v1::RUN_SETTING) continue;
    ASSERT_NE(p.config, nullptr) << p.path;
    const auto& changed = static_cast<const v1::MechanicsConfig&>(*p.config);
    EXPECT_FALSE(parameters_from_proto(changed) == base)
        << p.path << " is declared in messages.proto but parameters_from_proto ignores it";
    ++checked;
  }
  EXPECT_GT(checked, 25);
}

TEST(MechanicsParameters, EveryBackendPropertyIsConsumed) {
  const auto declared = angio::protocol::with_defaults<v1::FiniteStrainProperties>();
  const auto base = parameters_from_proto(with_resolved_properties(angio::protocol::default_mechanics_config()));
  for (const auto& p : angio::test::perturb_each_parameter(declared, "mechanics.backend_properties")) {
    ASSERT_NE(p.config, nullptr) << p.path;
    v1::MechanicsConfig c = angio::protocol::default_mechanics_config();
    for (auto& q : angio::protocol::properties_of(*p.config)) *c.add_backend_properties() = q;
    EXPECT_FALSE(parameters_from_proto(c) == base) << p.path << " is declared but the mapping ignores it";
  }
}
