#pragma once

#include <memory>
#include <vector>

#include "cdf_mppi/cdf/ContactLibrary.h"
#include "cdf_mppi/cdf/ContactSet.h"
#include "cdf_mppi/cdf/DistanceField.h"

namespace cdf_mppi {

/// CDF of any serial arm with a revolute first joint, built from its robot
/// model alone: no pretrained weights.
///
/// For a ball and a configuration q, every body of the robot (ContactSet) is
/// a candidate; a body whose workspace clearance s gives a lower bound
/// s / speedBound above the best distance found so far is skipped. For the
/// others, q itself and the `libraryStarts` stored contact configurations
/// (ContactLibrary) nearest to q are projected onto the body's contact set;
/// the nearest converged projection gives the value and, through the
/// direction from it to q, the gradient (a wider second round runs when no
/// projection converges). Every value is the distance to a
/// configuration that really is in contact, so the field can only err
/// upwards, by missing the nearest basin. A q in collision gets minus the
/// distance to leave the deepest body it is in. Balls of radius r are
/// handled exactly (the paper uses points; its future work asks for balls).
class ContactLibraryCdf : public DistanceField {
 public:
  struct Options {
    int libraryStarts = 1;    ///< stored configurations refined per body
    int iterations = 25;      ///< SQP iterations per projection
    double tolerance = 1e-7;  ///< |clearance| (m) that counts as contact
  };

  ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                    std::shared_ptr<const ContactLibrary> library, std::vector<Sphere> obstacles,
                    const Options& options);
  ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                    std::shared_ptr<const ContactLibrary> library, std::vector<Sphere> obstacles)
      : ContactLibraryCdf(std::move(robot), std::move(library), std::move(obstacles), Options()) {}

  std::size_t dof() const override { return robot_->dof(); }
  void evaluate(const Eigen::VectorXd& q, std::size_t obstacle, FieldValue& out) const override;
  using DistanceField::evaluate;
  void nearest(const Eigen::VectorXd& q, FieldValue& out) const override;
  using DistanceField::nearest;
  double collisionDepth(const Eigen::VectorXd& q) const override;

  const ContactSet& contacts() const { return contacts_; }
  /// The starts the field projects from first for (q, ball, body): q itself,
  /// then the nearest stored configurations. When none reaches the contact
  /// set (for any body), a second round uses 4 libraryStarts + 4 of them and
  /// three times the iterations. A reference must include them.
  void starts(const Eigen::VectorXd& q, const Sphere& ball, int body,
              std::vector<ContactSet::Vector>& out) const;
  /// q itself and the `stored` nearest stored configurations (at most 64).
  void starts(const Eigen::VectorXd& q, const Sphere& ball, int body, int stored,
              std::vector<ContactSet::Vector>& out) const;

 private:
  void evaluateFree(const Eigen::VectorXd& q, std::size_t obstacle, const double* clearances,
                    double bound, FieldValue& out) const;
  void evaluateInside(const Eigen::VectorXd& q, std::size_t obstacle, const double* clearances,
                      FieldValue& out) const;

  std::shared_ptr<const RobotModel> robot_;
  std::shared_ptr<const ContactLibrary> library_;
  ContactSet contacts_;
  Options options_;
};

}  // namespace cdf_mppi
