#include "cdf_mppi/experiments/CdfQp.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <cmath>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

struct CdfQp::Problem {
  Eigen::VectorXd q, goal, tracking, effort, lowerU, upperU, solution, warmStart;
  Eigen::VectorXd lowerMultipliers, upperMultipliers, constraintMultipliers;
  Eigen::MatrixXd gradients;  // one row per obstacle: grad f_c
  Eigen::VectorXd rightHandSides;
  double dt = 0.01;
};

namespace {

using Ipopt::Index;
using Ipopt::Number;

/// The per-step QP in IPOPT's terms: dense linear constraints, diagonal Hessian.
class QpNlp : public Ipopt::TNLP {
 public:
  explicit QpNlp(CdfQp::Problem& p) : p_(p) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnzJacobian, Index& nnzHessian,
                    IndexStyleEnum& style) override {
    n = static_cast<Index>(p_.q.size());
    m = static_cast<Index>(p_.gradients.rows());
    nnzJacobian = n * m;
    nnzHessian = n;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i)
      xl[i] = p_.lowerU[i], xu[i] = p_.upperU[i];
    for (Index j = 0; j < m; ++j)
      gl[j] = -2e19, gu[j] = p_.rightHandSides[j];
    return true;
  }
  bool get_starting_point(Index n, bool initX, Number* x, bool initZ, Number* zl, Number* zu,
                          Index m, bool initLambda, Number* lambda) override {
    if (initX)
      for (Index i = 0; i < n; ++i)
        x[i] = std::clamp(p_.warmStart[i], p_.lowerU[i], p_.upperU[i]);
    // Multipliers of the previous step: this step's problem is a small change of it.
    const bool have = p_.lowerMultipliers.size() == n && p_.constraintMultipliers.size() == m;
    if (initZ)
      for (Index i = 0; i < n; ++i)
        zl[i] = have ? p_.lowerMultipliers[i] : 1.0, zu[i] = have ? p_.upperMultipliers[i] : 1.0;
    if (initLambda)
      for (Index j = 0; j < m; ++j)
        lambda[j] = have ? p_.constraintMultipliers[j] : 0.0;
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    const Eigen::Map<const Eigen::VectorXd> u(x, n);
    const Eigen::VectorXd e = p_.q + p_.dt * u - p_.goal;
    f = e.dot(p_.tracking.cwiseProduct(e)) + u.dot(p_.effort.cwiseProduct(u));
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    const Eigen::Map<const Eigen::VectorXd> u(x, n);
    const Eigen::VectorXd e = p_.q + p_.dt * u - p_.goal;
    Eigen::Map<Eigen::VectorXd>(grad, n) =
        2 * p_.dt * p_.tracking.cwiseProduct(e) + 2 * p_.effort.cwiseProduct(u);
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    const Eigen::Map<const Eigen::VectorXd> u(x, n);
    Eigen::Map<Eigen::VectorXd>(g, m) = -p_.dt * (p_.gradients * u);
    return true;
  }
  bool eval_jac_g(Index n, const Number*, bool, Index m, Index, Index* rows, Index* cols,
                  Number* values) override {
    for (Index j = 0, k = 0; j < m; ++j) {
      for (Index i = 0; i < n; ++i, ++k) {
        if (values)
          values[k] = -p_.dt * p_.gradients(j, i);
        else
          rows[k] = j, cols[k] = i;
      }
    }
    return true;
  }
  bool eval_h(Index n, const Number*, bool, Number objFactor, Index, const Number*, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    for (Index i = 0; i < n; ++i) {
      if (values)
        values[i] = objFactor * 2 * (p_.dt * p_.dt * p_.tracking[i] + p_.effort[i]);
      else
        rows[i] = cols[i] = i;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* zl,
                         const Number* zu, Index m, const Number*, const Number* lambda, Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    p_.solution = Eigen::Map<const Eigen::VectorXd>(x, n);
    p_.lowerMultipliers = Eigen::Map<const Eigen::VectorXd>(zl, n);
    p_.upperMultipliers = Eigen::Map<const Eigen::VectorXd>(zu, n);
    p_.constraintMultipliers = Eigen::Map<const Eigen::VectorXd>(lambda, m);
  }

 private:
  CdfQp::Problem& p_;
};

}  // namespace

struct CdfQp::Solver {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp;
  bool solved = false;
};

CdfQp::CdfQp(std::shared_ptr<const DistanceField> field, Eigen::VectorXd lower,
             Eigen::VectorXd upper, const Parameters& parameters)
    : distanceField_(std::move(field)),
      lower_(std::move(lower)),
      upper_(std::move(upper)),
      parameters_(parameters),
      problem_(std::make_unique<Problem>()),
      solver_(std::make_unique<Solver>()),
      workspace_(distanceField_->makeWorkspace()) {
  const Eigen::Index n = lower_.size();
  if (parameters_.trackingWeights.size() != n || parameters_.effortWeights.size() != n)
    throw Error("QP: tracking and effort weights need one value per joint (" + std::to_string(n) +
                ")");
  if (!(parameters_.timeStep > 0)) throw Error("QP: 'timeStep' must be positive");
  problem_->tracking = parameters_.trackingWeights;
  problem_->effort = parameters_.effortWeights;
  problem_->dt = parameters_.timeStep;
  solver_->app = IpoptApplicationFactory();
  Ipopt::OptionsList& options = *solver_->app->Options();
  options.SetStringValue("sb", "yes");
  options.SetIntegerValue("print_level", 0);
  options.SetIntegerValue("max_iter", parameters_.maxIterations);
  options.SetNumericValue("tol", 1e-8);
  options.SetStringValue("hessian_constant", "yes");
  options.SetStringValue("jac_c_constant", "yes");
  options.SetStringValue("jac_d_constant", "yes");
  options.SetStringValue("mu_strategy", "monotone");
  options.SetStringValue("warm_start_init_point", "yes");
  options.SetNumericValue("mu_init", 1e-6);
  options.SetNumericValue("warm_start_bound_push", 1e-6);
  options.SetNumericValue("warm_start_mult_bound_push", 1e-6);
  if (solver_->app->Initialize() != Ipopt::Solve_Succeeded)
    throw Error("QP: IPOPT failed to start");
  solver_->nlp = new QpNlp(*problem_);
}

CdfQp::~CdfQp() = default;

void CdfQp::reset(const Eigen::VectorXd&, const Eigen::VectorXd& goal, std::uint64_t) {
  goal_ = goal;
  problem_->goal = goal;
  problem_->warmStart = Eigen::VectorXd::Zero(lower_.size());
  problem_->lowerMultipliers.resize(0);
  failedSolves_ = 0;
}

void CdfQp::step(const Eigen::VectorXd& q, Eigen::VectorXd& next) {
  Problem& p = *problem_;
  const double dt = parameters_.timeStep;
  p.q = q;
  p.lowerU = ((lower_ - q) / dt).cwiseMax(-parameters_.maxVelocity);
  p.upperU = ((upper_ - q) / dt).cwiseMin(parameters_.maxVelocity);
  const std::size_t m = distanceField_->obstacles().size();
  // A ball's constraint can bind only where ln(f_c + gamma) is below the
  // largest -grad f_c . u dt over U, at most dt maxVelocity sqrt(n) for a
  // unit gradient (10% slack): farther balls get a row that always holds
  // (0 <= that bound), which keeps IPOPT's problem structure fixed.
  const double reach =
      1.1 * dt * parameters_.maxVelocity * std::sqrt(static_cast<double>(q.size()));
  p.gradients.setZero(static_cast<Eigen::Index>(m), q.size());
  p.rightHandSides.setConstant(static_cast<Eigen::Index>(m), reach);
  distanceField_->within(q, std::exp(reach) - parameters_.safetyMargin, workspace_, near_);
  for (const FieldValue& value : near_) {
    if (value.obstacle < 0) continue;  // a self pair: not the paper's constraint
    const auto j = static_cast<Eigen::Index>(value.obstacle);
    p.gradients.row(j) = value.gradient.transpose();
    // Inside an obstacle deeper than gamma the logarithm is undefined: the
    // constraint then asks for a very large escape rate, i.e. is infeasible.
    p.rightHandSides[j] = std::log(std::max(value.distance + parameters_.safetyMargin, 1e-12));
  }
  // After the first solve the problem's structure is known: re-optimising
  // keeps IPOPT's and MUMPS's set-up, most of the cost of a solve this small.
  const Ipopt::ApplicationReturnStatus status = solver_->solved
                                                    ? solver_->app->ReOptimizeTNLP(solver_->nlp)
                                                    : solver_->app->OptimizeTNLP(solver_->nlp);
  solver_->solved = true;
  if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level)
    ++failedSolves_;
  Eigen::VectorXd u = p.solution.size() == q.size() ? p.solution : Eigen::VectorXd::Zero(q.size());
  u = u.cwiseMax(p.lowerU).cwiseMin(p.upperU);
  p.warmStart = u;
  next = q + dt * u;
}

}  // namespace cdf_mppi
