// The contact-material table both engines read their contact parameters from.
#include <doctest/doctest.h>

#include <bpcm/law/contact_table.hpp>
#include <bpcm/law/linear_spring_dashpot.hpp>

#include "support.hpp"

using bpcm::contact_table;
using bpcm::linear_spring_dashpot;

TEST_CASE("contact table: symmetric pairs, growth keeps what was set, unset pairs are errors") {
  contact_table<linear_spring_dashpot::params> t;
  CHECK(t.materials() == 0);
  CHECK(t.find(0, 0) == nullptr);
  CHECK(t.only_material() == nullptr);

  t.set(0, 0, linear_spring_dashpot::params(1e5, 2e4, 1.0, 0.0, 0.5));
  REQUIRE(t.only_material() != nullptr);
  CHECK(t.only_material()->kn == 1e5);

  // Growing to three materials keeps (0, 0) and sets (2, 1) in both orders.
  t.set(2, 1, linear_spring_dashpot::params(3e5, 6e4, 2.0, 0.0, 0.3));
  CHECK(t.materials() == 3);
  CHECK(t.only_material() == nullptr);
  CHECK(t.at(0, 0).kn == 1e5);
  CHECK(t.at(1, 2).kn == 3e5);
  CHECK(t.at(2, 1).mu == 0.3);
  CHECK(t.find(0, 1) == nullptr);
  CHECK(t.find(-1, 0) == nullptr);
  CHECK(t.find(0, 7) == nullptr);
  CHECK(bpcm::test::message_of([&] { (void)t.at(1, 0); }) ==
        "bpcm: no contact parameters between contact materials 1 and 0 (call set_contact first)");
  CHECK(bpcm::test::message_of([&] { t.set(-1, 0, t.at(0, 0)); }) ==
        "bpcm: contact material ids must be >= 0, got -1 and 0");

  // The stored form round-trips; a stored form of the wrong size is refused.
  const auto copy = contact_table<linear_spring_dashpot::params>::restore(
      t.materials(), t.entries(), t.entries_set());
  CHECK(copy.at(2, 1).kn == 3e5);
  CHECK(copy.find(0, 2) == nullptr);
  CHECK(bpcm::test::message_of([&] {
          (void)contact_table<linear_spring_dashpot::params>::restore(2, t.entries(),
                                                                      t.entries_set());
        }) == "bpcm: contact table: 9 entries and 9 flags for 2 materials");
}
