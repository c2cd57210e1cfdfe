// Problem-file validation: every error names file, line, column and key.
#include <catch2/catch.hpp>

#include "io/config/ProblemConfig.hpp"
#include "problems/Kind.hpp"
#include "neighbors/NeighborSearch.hpp"
#include "scheme/PairwiseFlux.hpp"
#include "scheme/Sweep.hpp"
#include "wls/Options.hpp"

using namespace lpm;

namespace {

const char* kValid = R"(# Uniform gas at rest
[problem]
name = "uniform"
dimension = 1

[domain]
lo = [0.0]
hi = [1.0]

[boundary]
x = "periodic"

[particles]
spacing = 0.01

[[fluid]]
name = "gas"
geometry = { shape = "line", lo = [0.0], hi = [1.0] }
eos = { type = "polytropic", gamma = 1.4 }
initial = { kind = "uniform", density = 1.0, pressure = 1.0 }

[scheme]
method = "upwind"

[time]
end_time = 0.1
cfl = 0.5

[output]
interval = 0.05
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    read_problem_text("p.toml", text, overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  REQUIRE(pos != std::string::npos);
  return s.replace(pos, from.size(), to);
}

}  // namespace

TEST_CASE("a valid problem resolves with defaults recorded", "[config]") {
  const ProblemSpec p = read_problem_text("p.toml", kValid, {});
  CHECK(p.dimension == 1);
  CHECK(p.particles.spacing == 0.01);
  CHECK(p.boundary[0][0] == BoundaryKind::Periodic);
  REQUIRE(p.output.times.size() == 2);
  CHECK(p.output.times[1] == Approx(0.1));
  CHECK(std::holds_alternative<Polytropic>(p.fluids.at(0).eos));
  bool has_default_search = false;
  for (const auto& k : p.resolved)
    if (k.path == "scheme.neighbor_search") has_default_search = k.defaulted && k.value == "\"automatic\"";
  CHECK(has_default_search);
}

TEST_CASE("errors name file, line, column and key", "[config]") {
  CHECK(error_of(replace(kValid, "cfl = 0.5", "cfl = -1.0")) ==
        "p.toml:27:7: time.cfl: must be in (0, 1], got -1");
  CHECK(error_of(replace(kValid, "cfl = 0.5", "cfl = \"big\"")) ==
        "p.toml:27:7: time.cfl: expected a number, got string \"big\"");
  CHECK(error_of(replace(kValid, "cfl = 0.5", "cfl = 0.5\ncfll = 3")) == "p.toml:28:8: time.cfll: unknown key (see README, 'Problem file keys')");
  CHECK(error_of(replace(kValid, "spacing = 0.01", "spacing = -0.01")) ==
        "p.toml:14:11: particles.spacing: must be > 0, got -0.01");
  CHECK(error_of(replace(kValid, "gamma = 1.4", "gamma = 1.0")).find("fluid.0.eos.gamma: must be > 1") !=
        std::string::npos);
  CHECK(error_of(replace(kValid, "end_time = 0.1\n", "")).find("time.end_time: missing required key") !=
        std::string::npos);
  CHECK(error_of(replace(kValid, "dimension = 1", "dimension = 4")).rfind("p.toml:4:13: problem.dimension", 0) == 0);
  CHECK(error_of(replace(kValid, "[scheme]\nmethod = \"upwind\"\n", "")) ==
        "p.toml:1:1: scheme: missing required section [scheme]");
  CHECK(error_of(replace(kValid, "name = \"gas\"", "name = \"gas\"\ncolor = 1")) ==
        "p.toml:18:9: fluid.0.color: unknown key (see README, 'Problem file keys')");
  CHECK(error_of(replace(kValid, "x = \"periodic\"", "x = [\"periodic\", \"wall\"]"))
            .find("boundary.x: periodic must apply to both sides") != std::string::npos);
  CHECK(error_of(replace(kValid, "[problem]", "[problem")).rfind("p.toml:2:", 0) == 0);
}

TEST_CASE("stiffened gas rejects P <= -Pinf", "[config]") {
  std::string t = replace(kValid, "type = \"polytropic\", gamma = 1.4", "type = \"stiffened_gas\", gamma = 6, Pinf = 7000");
  CHECK(error_of(replace(t, "pressure = 1.0", "pressure = -6999.0")).empty());
  CHECK(error_of(replace(t, "pressure = 1.0", "pressure = -7000.0")).find("fluid.0.initial.pressure") !=
        std::string::npos);
}

TEST_CASE("--set overrides keys with type checking", "[config]") {
  const ProblemSpec p = read_problem_text("p.toml", kValid, {"particles.spacing=0.005", "scheme.method=beam_warming",
                                                              "time.cfl=1"});
  CHECK(p.particles.spacing == 0.005);
  CHECK(p.scheme.method == "beam_warming");
  CHECK(p.time.cfl == 1.0);
  CHECK(error_of(kValid, {"time.cfl=abc"}) == "--set time.cfl=abc: time.cfl: expected a number, got string \"abc\"");
  CHECK(error_of(kValid, {"time.cfll=1"}) == "--set time.cfll=1: time.cfll: unknown key (see README, 'Problem file keys')");
  CHECK(error_of(kValid, {"fluid.0.eos.gamma=0.5"}) == "--set fluid.0.eos.gamma=0.5: fluid.0.eos.gamma: must be > 1, got 0.5");
  CHECK(error_of(kValid, {"fluid.3.name=x"}).find("index 3 out of range") != std::string::npos);
  CHECK(error_of(kValid, {"nonsense"}).find("expected section.key=value") != std::string::npos);
  // An integer literal a double does not hold exactly (2^53 + 1) is a number like any other (it
  // was "bad optional access", exit 1, naming no key): the nearest double, 2^53.
  const ProblemSpec big = read_problem_text("p.toml", kValid, {"fluid.0.initial.pressure=9007199254740993"});
  CHECK(big.fluids[0].initial->state(Vec<1>(0.0)).pressure == 9007199254740992.0);
  CHECK(read_problem_text("p.toml", kValid, {"output.interval=9007199254740993", "time.end_time=1e16"}).output.times[0] ==
        9007199254740992.0);
}

// Each option's names come from its module's own table (the list the config offers and lpm info
// prints) and map back to themselves: a name added to a list without its enum value, or the
// reverse, fails here.
TEST_CASE("option names round-trip through their modules' maps", "[config]") {
  for (const auto& n : scheme_method_names()) CHECK(scheme_method_name(scheme_method_from_name(n)) == n);
  for (const auto& n : limiter_names()) CHECK(limiter_name(limiter_from_name(n)) == n);
  for (const auto& n : search_method_names()) CHECK(search_method_name(search_method_from_name(n)) == n);
  for (const auto& n : pair_cfl_names()) CHECK(pair_cfl_name(pair_cfl_from_name(n)) == n);
  for (const auto& n : pair_step_names()) CHECK(pair_step_name(pair_step_from_name(n)) == n);
  for (const auto& n : weight_kind_names()) CHECK(std::string(to_string(weight_kind_from_string(n))) == n);
  for (const auto& n : boundary_kind_names()) {
    const auto k = static_cast<BoundaryKind>(&n - boundary_kind_names().data());
    CHECK(boundary_kind_name(k) == n);
  }
  CHECK(volume_update_names() == std::vector<std::string>{"characteristic", "mass"});
  CHECK(eos_type_names() == std::vector<std::string>{"polytropic", "stiffened_gas", "mie_gruneisen"});
  CHECK_THROWS_AS(limiter_from_name("superbee"), std::invalid_argument);
  CHECK_THROWS_AS(scheme_method_from_name("lax_wendroff"), std::invalid_argument);
}

// The implicit stepper's keys (time.stepper = "ark_implicit"): names, where they are read, and the
// CFL number, which may exceed 1 for it only. Every error names the file, line and key.
TEST_CASE("implicit ARKODE keys are validated", "[config]") {
  auto with = [](const std::string& lines) {
    return replace(kValid, "cfl = 0.5\n", "integrator = \"arkode\"\n" + lines + "\n");
  };
  const ProblemSpec ok = read_problem_text(
      "p.toml", with("stepper = \"ark_implicit\"\nimplicit_table = \"SDIRK_2_1_2\"\nlinear_solver = \"spgmr\"\ncfl = 8.0"),
      {});
  CHECK(ok.time.stepper == "ark_implicit");
  CHECK(ok.time.implicit_table == "SDIRK_2_1_2");
  CHECK(ok.time.linear_solver == "spgmr");
  CHECK(ok.time.cfl == 8.0);
  const ProblemSpec defaults = read_problem_text("p.toml", with("stepper = \"ark_implicit\""), {});
  CHECK(defaults.time.implicit_table == "ARK324L2SA_DIRK_4_2_3");
  CHECK(defaults.time.linear_solver == "klu");

  const std::string table = error_of(with("stepper = \"ark_implicit\"\nimplicit_table = \"BACKWARD_EULER\""));
  CHECK_THAT(table, Catch::Contains("p.toml:"));
  CHECK_THAT(table, Catch::Contains("implicit_table"));
  CHECK_THAT(table, Catch::Contains("SDIRK_2_1_2"));  // the list of choices
  const std::string solver = error_of(with("stepper = \"ark_implicit\"\nlinear_solver = \"umfpack\""));
  CHECK_THAT(solver, Catch::Contains("p.toml:"));
  CHECK_THAT(solver, Catch::Contains("linear_solver"));
  CHECK_THAT(solver, Catch::Contains("klu"));
  const std::string misplaced = error_of(with("implicit_table = \"SDIRK_2_1_2\""));
  CHECK_THAT(misplaced, Catch::Contains("implicit_table"));
  CHECK_THAT(misplaced, Catch::Contains("ark_implicit"));
  const std::string explicit_cfl = error_of(with("cfl = 2.0"));
  CHECK_THAT(explicit_cfl, Catch::Contains("cfl"));
  CHECK_THAT(explicit_cfl, Catch::Contains("(0, 1]"));
  const std::string negative = error_of(with("stepper = \"ark_implicit\"\ncfl = -1.0"));
  CHECK_THAT(negative, Catch::Contains("must be > 0"));

  // ark_imex: the explicit table defaults to the implicit one's ARK partner and must pair with it.
  const ProblemSpec imex = read_problem_text("p.toml", with("stepper = \"ark_imex\""), {});
  CHECK(imex.time.table == "ARK324L2SA_ERK_4_2_3");
  CHECK(imex.time.implicit_table == "ARK324L2SA_DIRK_4_2_3");
  const std::string unpaired = error_of(with("stepper = \"ark_imex\"\ntable = \"SSP_RK3\""));
  CHECK_THAT(unpaired, Catch::Contains("p.toml:"));
  CHECK_THAT(unpaired, Catch::Contains("no ARK pair"));
  const std::string orphan = error_of(with("stepper = \"ark_imex\"\nimplicit_table = \"SDIRK_2_1_2\""));
  CHECK_THAT(orphan, Catch::Contains("implicit_table"));
  CHECK_THAT(orphan, Catch::Contains("no explicit partner"));

  // ARKODE's stepper and table given to the native stepper are errors, not silently ignored.
  for (const std::string line : {"stepper = \"ark_imex\"", "table = \"SSP_RK3\""}) {
    const std::string native = error_of(replace(kValid, "cfl = 0.5\n", "cfl = 0.5\n" + line + "\n"));
    CHECK_THAT(native, Catch::Contains("p.toml:"));
    CHECK_THAT(native, Catch::Contains(line.substr(0, line.find(' '))));
    CHECK_THAT(native, Catch::Contains("time.integrator = \"arkode\""));
  }
}
