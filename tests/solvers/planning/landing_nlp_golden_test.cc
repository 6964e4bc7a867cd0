// Regression guard for refactors of the landing NLP: for 12 option sets and 5 falling
// conditions (applied one after the other to the same object, as SetCondition is used) it
// compares sizes, the row and variable families, the Jacobian and Hessian structures, the
// bounds, the initial point and every evaluation (objective, gradient, constraints, Jacobian,
// Hessian with multipliers, Unpack) at the initial point and at a perturbed point against a
// small stored reference (data/landing_nlp_golden.txt). Integers (sizes, structure checksums)
// must match exactly; the floating-point summaries to 1e-10 relative to the magnitude of what
// they sum (the reference was written by the code before a refactor; other compilers and
// targets may round differently, so the stored check is not bitwise).
//
// Tools (environment variables):
//   LANDKIT_NLP_GOLDEN_DUMP=<file>   also writes EVERY number (hex floats, bitwise) of every
//                                    case to <file>; compare two such dumps with cmp.
//   LANDKIT_NLP_GOLDEN_WRITE=<file>  writes the summaries in the reference format to <file>
//                                    (to regenerate the reference after an intended change).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "solvers/planning/landing_nlp.h"
#include "tests/solvers/planning/nlp_test_model.h"

namespace landkit::solvers {
namespace {

struct OptionSet {
  std::string name;
  LandingNlpOptions options;
};

std::vector<OptionSet> OptionSets() {
  std::vector<OptionSet> sets;
  auto add = [&](const std::string& name, auto edit) {
    LandingNlpOptions o;
    edit(o);
    sets.push_back({name, o});
  };
  add("default", [](LandingNlpOptions&) {});
  add("regularized", [](LandingNlpOptions& o) { o.objective = Objective::kRegularized; });
  add("regularized_all", [](LandingNlpOptions& o) {
    o.objective = Objective::kRegularized;
    o.weight_omega_running = 0.3;
    o.weight_force_rate = 0.2;
    o.weight_foot = 3.0;
    o.weight_force_effort = 0.1;
    o.weight_joint = 0.5;
    o.weight_load_share = 0.7;
    o.force_effort_fz_share = 1.3;
  });
  add("forward_euler", [](LandingNlpOptions& o) { o.transcription = Transcription::kForwardEuler; });
  add("trapezoidal", [](LandingNlpOptions& o) { o.transcription = Transcription::kTrapezoidal; });
  add("no_kinematics", [](LandingNlpOptions& o) { o.kinematics = false; });
  add("no_kinematics_regularized", [](LandingNlpOptions& o) {
    o.kinematics = false;
    o.objective = Objective::kRegularized;
    o.weight_load_share = 0.4;
  });
  add("no_knee", [](LandingNlpOptions& o) { o.knee_constraint = false; });
  add("body_frame", [](LandingNlpOptions& o) { o.initial_feet = InitialFeet::kBodyFrame; });
  add("fixed_initial_feet", [](LandingNlpOptions& o) { o.free_initial_feet = false; });
  add("no_heading_frame", [](LandingNlpOptions& o) { o.heading_frame = false; });
  add("unscaled_forces", [](LandingNlpOptions& o) { o.scale_forces = false; });
  add("fixed_box", [](LandingNlpOptions& o) {
    o.box.velocity_adaptive = false;
    o.knee_min_height = 0.02;
  });
  return sets;
}

struct NamedCondition {
  std::string name;
  FallCondition condition;
};

std::vector<NamedCondition> Conditions() {
  auto make = [](Eigen::Vector3d rpy, Eigen::Vector3d w, Eigen::Vector3d v) {
    FallCondition c;
    c.rpy = rpy;
    c.omega_B = w;
    c.v_W = v;
    return c;
  };
  return {
      {"level", make({0, 0, 0}, {0, 0, 0}, {0, 0, -3})},
      {"rolled", make({1.0, 0, 0}, {0, 0, 0}, {0, 0, -3})},
      {"pitched", make({0, -0.8, 0}, {0, 1.0, 0}, {0.5, 0, -3})},
      {"fast", make({0.1, 0.2, 0}, {0, 0, 0}, {0, 0, -7})},
      {"yawed", make({0.2, -0.3, 0.9}, {0.5, -0.7, 0.2}, {1.5, -1.0, -4})},
  };
}

// Order-sensitive summaries of a vector: sum w_i v_i and sum |v_i| over the finite entries
// (|v| < 1e19), and an exact checksum of where the infinite ones are.
struct VecSummary {
  double weighted = 0.0, magnitude = 0.0;
  std::int64_t inf_sum = 0;
};
void Accumulate(VecSummary& s, const std::vector<double>& v) {
  for (size_t i = 0; i < v.size(); ++i) {
    if (std::abs(v[i]) >= 1e19) {
      s.inf_sum += static_cast<std::int64_t>(i % 101 + 1) * (v[i] > 0 ? 1 : -1);
    } else {
      s.weighted += v[i] * (1.0 + static_cast<double>(i % 7) * 0.125);
      s.magnitude += std::abs(v[i]);
    }
  }
}
std::int64_t IntChecksum(const std::vector<int>& v) {
  std::int64_t s = 0;
  for (size_t i = 0; i < v.size(); ++i)
    s += static_cast<std::int64_t>(v[i] + 2) * static_cast<std::int64_t>(i % 97 + 1);
  return s;
}

void DumpDoubles(std::ostream* out, const char* what, const std::vector<double>& v) {
  if (out == nullptr) return;
  *out << what << " " << v.size();
  char buf[64];
  for (double d : v) {
    std::snprintf(buf, sizeof(buf), " %a", d);
    *out << buf;
  }
  *out << "\n";
}
void DumpInts(std::ostream* out, const char* what, const std::vector<int>& v) {
  if (out == nullptr) return;
  *out << what << " " << v.size();
  for (int i : v) *out << " " << i;
  *out << "\n";
}

std::vector<double> Flatten(const Eigen::Matrix<double, 12, Eigen::Dynamic>& m) {
  return std::vector<double>(m.data(), m.data() + m.size());
}

// Everything the NLP exposes for its current condition: exact integers (appended to `ints`)
// and three groups of floating-point summaries (bounds + initial point, evaluations at the
// initial point, evaluations at a perturbed point).
struct StateSummary {
  std::vector<std::int64_t> ints;
  VecSummary bounds, at_init, at_perturbed;
};

StateSummary Summarize(LandingNlp& nlp, std::ostream* dump) {
  StateSummary s;
  const NlpSizes sz = nlp.Sizes();
  s.ints = {sz.n, sz.m, sz.nnz_jac, sz.nnz_hess};
  std::vector<int> jr(sz.nnz_jac), jc(sz.nnz_jac), hr(sz.nnz_hess), hc(sz.nnz_hess);
  nlp.JacobianStructure(jr, jc);
  nlp.HessianStructure(hr, hc);
  std::vector<int> row_family(sz.m), var_family(sz.n), var_stage(sz.n), row_stage(sz.m);
  for (int r = 0; r < sz.m; ++r) row_family[r] = nlp.ConstraintFamily(r);
  for (int v = 0; v < sz.n; ++v) var_family[v] = nlp.VariableFamily(v);
  nlp.StageStructure(var_stage, row_stage);
  for (const std::vector<int>* v :
       {&jr, &jc, &hr, &hc, &row_family, &var_family, &var_stage, &row_stage})
    s.ints.push_back(IntChecksum(*v));
  if (dump != nullptr) {
    *dump << "sizes " << sz.n << " " << sz.m << " " << sz.nnz_jac << " " << sz.nnz_hess << "\n";
    DumpInts(dump, "jac_rows", jr);
    DumpInts(dump, "jac_cols", jc);
    DumpInts(dump, "hess_rows", hr);
    DumpInts(dump, "hess_cols", hc);
    DumpInts(dump, "row_family", row_family);
    DumpInts(dump, "var_family", var_family);
    DumpInts(dump, "var_stage", var_stage);
    DumpInts(dump, "row_stage", row_stage);
  }
  std::vector<double> xl(sz.n), xu(sz.n), gl(sz.m), gu(sz.m), x0(sz.n);
  nlp.Bounds(xl, xu, gl, gu);
  nlp.InitialPoint(x0);
  for (const auto& [name, v] : {std::pair<const char*, const std::vector<double>*>{"x_l", &xl},
                                {"x_u", &xu},
                                {"g_l", &gl},
                                {"g_u", &gu},
                                {"x_init", &x0}}) {
    DumpDoubles(dump, name, *v);
    Accumulate(s.bounds, *v);
  }
  s.ints.push_back(s.bounds.inf_sum);
  std::vector<double> x1(sz.n);
  for (int i = 0; i < sz.n; ++i) x1[i] = x0[i] + 0.02 * std::sin(1.3 * i + 0.1);
  std::vector<double> lambda(sz.m);
  for (int j = 0; j < sz.m; ++j) lambda[j] = std::cos(0.7 * j) * (1.0 + j % 3);
  for (int p = 0; p < 2; ++p) {
    const std::vector<double>& x = p == 0 ? x0 : x1;
    VecSummary& acc = p == 0 ? s.at_init : s.at_perturbed;
    std::vector<double> obj = {nlp.Objective(x)};
    std::vector<double> grad(sz.n), g(sz.m), jac(sz.nnz_jac), hess(sz.nnz_hess),
        hess0(sz.nnz_hess);
    nlp.ObjectiveGradient(x, grad);
    nlp.Constraints(x, g);
    nlp.JacobianValues(x, jac);
    nlp.HessianValues(x, 0.8, lambda, hess);
    nlp.HessianValues(x, 0.0, lambda, hess0);
    const LandingPlan plan = nlp.Unpack(x);
    std::vector<double> packed = nlp.Pack(plan);
    for (const auto& [name, v] :
         {std::pair<const char*, std::vector<double>>{"objective", obj},
          {"gradient", grad},
          {"g", g},
          {"jacobian", jac},
          {"hessian", hess},
          {"hessian_sigma0", hess0},
          {"plan_t", plan.t},
          {"plan_x", Flatten(plan.x)},
          {"plan_c", Flatten(plan.c)},
          {"plan_f", Flatten(plan.f)},
          {"plan_q", Flatten(plan.q)},
          {"plan_tau", Flatten(plan.tau)},
          {"packed", packed}}) {
      DumpDoubles(dump, name, v);
      Accumulate(acc, v);
    }
    s.ints.push_back(acc.inf_sum);
  }
  return s;
}

std::string Line(const std::string& name, const StateSummary& s) {
  std::ostringstream os;
  os << name;
  for (std::int64_t i : s.ints) os << " " << i;
  char buf[64];
  for (const VecSummary* v : {&s.bounds, &s.at_init, &s.at_perturbed}) {
    for (double d : {v->weighted, v->magnitude}) {
      std::snprintf(buf, sizeof(buf), " %.17g", d);
      os << buf;
    }
  }
  return os.str();
}

std::map<std::string, std::vector<std::string>> ReadReference(const std::string& path) {
  std::map<std::string, std::vector<std::string>> ref;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream is(line);
    std::string name, tok;
    is >> name;
    while (is >> tok) ref[name].push_back(tok);
  }
  return ref;
}

TEST(LandingNlpGolden, EveryOptionSetAndConditionMatchesTheStoredReference) {
  const plant::RobotModel model = testing::MakeTestRobotModel();
  const plant::SrbmParams srbm = testing::MakeTestSrbmParams(model);
  const char* dump_path = std::getenv("LANDKIT_NLP_GOLDEN_DUMP");
  const char* write_path = std::getenv("LANDKIT_NLP_GOLDEN_WRITE");
  std::ofstream dump_file, write_file;
  if (dump_path != nullptr) dump_file.open(dump_path);
  if (write_path != nullptr) {
    write_file.open(write_path);
    write_file << "# landing NLP golden summaries (tests/solvers/planning/landing_nlp_golden_test.cc)\n"
               << "# name, 15 exact integers, 6 floating-point summaries\n";
  }
  std::ostream* dump = dump_path != nullptr ? &dump_file : nullptr;
  // Every case first (so the tools write complete files), then the comparison.
  std::vector<std::pair<std::string, StateSummary>> cases;
  for (const OptionSet& set : OptionSets()) {
    LandingNlp nlp(model, srbm, set.options);
    std::vector<std::pair<std::string, const FallCondition*>> states = {{"construct", nullptr}};
    const std::vector<NamedCondition> conditions = Conditions();
    for (const NamedCondition& c : conditions) states.push_back({c.name, &c.condition});
    states.push_back({"level_again", &conditions.front().condition});
    for (const auto& [state_name, condition] : states) {
      if (condition != nullptr) nlp.SetCondition(*condition);
      const std::string name = set.name + "/" + state_name;
      if (dump != nullptr) *dump << "case " << name << "\n";
      cases.push_back({name, Summarize(nlp, dump)});
      if (write_path != nullptr) write_file << Line(name, cases.back().second) << "\n";
    }
  }
  EXPECT_EQ(cases.size(), OptionSets().size() * (Conditions().size() + 2));
  const auto ref =
      ReadReference(LANDKIT_SOURCE_DIR "/tests/solvers/planning/data/landing_nlp_golden.txt");
  ASSERT_EQ(ref.size(), cases.size()) << "reference file missing or of another case list";
  for (const auto& [name, s] : cases) {
    SCOPED_TRACE(name);
    const auto it = ref.find(name);
    ASSERT_NE(it, ref.end()) << "no reference for " << name;
    std::istringstream is(Line(name, s));
    std::string tok;
    is >> tok;
    std::vector<std::string> got;
    while (is >> tok) got.push_back(tok);
    ASSERT_EQ(got.size(), it->second.size());
    const size_t num_ints = s.ints.size();
    for (size_t i = 0; i < num_ints; ++i) EXPECT_EQ(got[i], it->second[i]) << "integer " << i;
    for (size_t i = num_ints; i + 1 < got.size(); i += 2) {
      const double w = std::stod(got[i]), w_ref = std::stod(it->second[i]);
      const double a = std::stod(got[i + 1]), a_ref = std::stod(it->second[i + 1]);
      const double tol = 1e-10 * std::max(1.0, a_ref);
      EXPECT_NEAR(w, w_ref, tol) << "summary " << i;
      EXPECT_NEAR(a, a_ref, tol) << "summary " << i + 1;
    }
  }
}

}  // namespace
}  // namespace landkit::solvers
