#include "core/control/dip_model.h"

#include <cmath>

#include "core/common/check.h"
#include "core/common/eigen_decompositions.h"

namespace balance::control {
namespace {

void CheckParameters(const char* function, const DipParameters& p) {
  RequireValid(p, function, Argument("p"));
}

// de Leva 1996, Table 4, males: mass fraction of body mass, segment length
// (mm, for the 1741 mm reference stature), COM position as a fraction of
// the length from the proximal end point, sagittal radius of gyration as a
// fraction of the length.
struct Segment {
  double mass_fraction, length_mm, com_from_proximal, radius_sagittal;
};
constexpr Segment kThigh{0.1416, 422.2, 0.4095, 0.329};    // hip JC - knee JC
constexpr Segment kShank{0.0433, 440.3, 0.4395, 0.251};    // knee JC - ankle JC
constexpr Segment kTrunk{0.4346, 603.3, 0.5138, 0.328};    // C7 - mid-hip
constexpr Segment kHead{0.0694, 242.9, 0.5002, 0.303};     // vertex - C7
constexpr Segment kUpperArm{0.0271, 281.7, 0.5772, 0.285}; // shoulder - elbow JC
constexpr Segment kForearm{0.0162, 268.9, 0.4574, 0.276};  // elbow - wrist JC
constexpr Segment kHand{0.0061, 86.2, 0.7900, 0.628};      // wrist JC - MET3
constexpr double kMidShoulderToMidHipMm = 515.5;           // trunk, 3rd def.
constexpr double kReferenceStatureM = 1.741;

// Accumulates point masses with own inertia along a link axis.
struct LinkAccumulator {
  double mass = 0.0, first_moment = 0.0, second_moment = 0.0, own_inertia = 0.0;
  void Add(double m, double position, double inertia) {
    mass += m;
    first_moment += m * position;
    second_moment += m * position * position;
    own_inertia += inertia;
  }
  double Com() const { return first_moment / mass; }
  double InertiaAboutCom() const {
    return own_inertia + second_moment - mass * Com() * Com();
  }
};

void AddSegment(LinkAccumulator* link, const Segment& s, int count,
                double body_mass, double scale, double com_position_m) {
  const double m = count * s.mass_fraction * body_mass;
  const double radius = s.radius_sagittal * s.length_mm * scale / 1000.0;
  link->Add(m, com_position_m, m * radius * radius);
}

}  // namespace

DipParameters DipParameters::Table1() { return DipParameters{}; }

DipParameters DipParameters::FromBodyMassAndHeight(double mass_kg, double height_m) {
  constexpr const char* kFn = "DipParameters::FromBodyMassAndHeight";
  Require(std::isfinite(mass_kg) && mass_kg >= 10.0 && mass_kg <= 400.0, kFn,
          Argument("mass_kg"), "must be in [10, 400]");
  Require(std::isfinite(height_m) && height_m >= 0.5 && height_m <= 2.6, kFn,
          Argument("height_m"), "must be in [0.5, 2.6]");
  const double s = height_m / kReferenceStatureM;  // length scale
  const double mm = s / 1000.0;
  // Link 1, positions measured upward from the ankle joint centre.
  LinkAccumulator legs;
  AddSegment(&legs, kShank, 2, mass_kg, s, kShank.length_mm * (1.0 - kShank.com_from_proximal) * mm);
  AddSegment(&legs, kThigh, 2, mass_kg, s,
             (kShank.length_mm + kThigh.length_mm * (1.0 - kThigh.com_from_proximal)) * mm);
  // Link 2, positions measured upward from the hip joint centre.
  LinkAccumulator hat;
  AddSegment(&hat, kTrunk, 1, mass_kg, s, kTrunk.length_mm * (1.0 - kTrunk.com_from_proximal) * mm);
  AddSegment(&hat, kHead, 1, mass_kg, s,
             (kTrunk.length_mm + kHead.length_mm * (1.0 - kHead.com_from_proximal)) * mm);
  const double shoulder = kMidShoulderToMidHipMm;  // arms hang down from here
  AddSegment(&hat, kUpperArm, 2, mass_kg, s,
             (shoulder - kUpperArm.length_mm * kUpperArm.com_from_proximal) * mm);
  AddSegment(&hat, kForearm, 2, mass_kg, s,
             (shoulder - kUpperArm.length_mm - kForearm.length_mm * kForearm.com_from_proximal) * mm);
  AddSegment(&hat, kHand, 2, mass_kg, s,
             (shoulder - kUpperArm.length_mm - kForearm.length_mm -
              kHand.length_mm * kHand.com_from_proximal) * mm);
  DipParameters p;
  p.m1 = legs.mass;
  p.l1 = (kShank.length_mm + kThigh.length_mm) * mm;
  p.c1 = legs.Com();
  p.j1 = legs.InertiaAboutCom();
  p.m2 = hat.mass;
  p.l2 = (kTrunk.length_mm + kHead.length_mm) * mm;
  p.c2 = hat.Com();
  p.j2 = hat.InertiaAboutCom();
  p.g = 9.81;
  return p;
}

bool DipParameters::IsValid(std::string* error) const {
  auto fail = [error](const char* message) {
    if (error != nullptr) *error = message;
    return false;
  };
  const double values[] = {m1, l1, c1, j1, m2, l2, c2, j2, g};
  for (double v : values) {
    if (!std::isfinite(v) || !(v > 0.0)) {
      return fail("m1, l1, c1, j1, m2, l2, c2, j2 and g must be finite and > 0");
    }
  }
  if (c1 > l1) return fail("c1 must not exceed l1");
  if (c2 > l2) return fail("c2 must not exceed l2");
  return true;
}

Eigen::Matrix2d DipMassMatrix(const DipParameters& p, const Eigen::Vector2d& q) {
  CheckParameters("DipMassMatrix", p);
  Require(AllFinite(q), "DipMassMatrix", Argument("q"), "must be finite");
  const double cos2 = std::cos(q(1));
  Eigen::Matrix2d M;
  M(0, 0) = p.j1 + p.m1 * p.c1 * p.c1 + p.j2 +
            p.m2 * (p.l1 * p.l1 + p.c2 * p.c2 + 2.0 * p.l1 * p.c2 * cos2);
  M(0, 1) = M(1, 0) = p.j2 + p.m2 * (p.c2 * p.c2 + p.l1 * p.c2 * cos2);
  M(1, 1) = p.j2 + p.m2 * p.c2 * p.c2;
  return M;
}

Eigen::Vector2d DipCoriolis(const DipParameters& p, const Eigen::Vector2d& q,
                            const Eigen::Vector2d& qdot) {
  CheckParameters("DipCoriolis", p);
  Require(AllFinite(q), "DipCoriolis", Argument("q"), "must be finite");
  Require(AllFinite(qdot), "DipCoriolis", Argument("qdot"), "must be finite");
  const double h = p.m2 * p.l1 * p.c2 * std::sin(q(1));
  return Eigen::Vector2d(-h * (2.0 * qdot(0) * qdot(1) + qdot(1) * qdot(1)),
                         h * qdot(0) * qdot(0));
}

Eigen::Vector2d DipGravity(const DipParameters& p, const Eigen::Vector2d& q) {
  CheckParameters("DipGravity", p);
  Require(AllFinite(q), "DipGravity", Argument("q"), "must be finite");
  const double s12 = std::sin(q(0) + q(1));
  return Eigen::Vector2d(-p.g * ((p.m1 * p.c1 + p.m2 * p.l1) * std::sin(q(0)) + p.m2 * p.c2 * s12),
                         -p.g * p.m2 * p.c2 * s12);
}

Eigen::Vector2d DipAcceleration(const DipParameters& p, const Eigen::Vector2d& q,
                                const Eigen::Vector2d& qdot, const Eigen::Vector2d& tau) {
  Require(AllFinite(tau), "DipAcceleration", Argument("tau"), "must be finite");
  const Eigen::Matrix2d M = DipMassMatrix(p, q);
  return M.llt().solve(tau - DipCoriolis(p, q, qdot) - DipGravity(p, q));
}

Eigen::Vector4d DipStateDerivative(const DipParameters& p, const Eigen::Vector4d& x,
                                   const Eigen::Vector2d& tau) {
  Require(AllFinite(x), "DipStateDerivative", Argument("x"), "must be finite");
  Eigen::Vector4d xdot;
  xdot << x.tail<2>(), DipAcceleration(p, x.head<2>(), x.tail<2>(), tau);
  return xdot;
}

double DipEnergy(const DipParameters& p, const Eigen::Vector4d& x) {
  const Eigen::Vector2d qdot = x.tail<2>();
  const double kinetic = 0.5 * qdot.dot(DipMassMatrix(p, x.head<2>()) * qdot);
  const double potential = p.g * ((p.m1 * p.c1 + p.m2 * p.l1) * std::cos(x(0)) +
                                  p.m2 * p.c2 * std::cos(x(0) + x(1)));
  return kinetic + potential;
}

LinearModel LinearizeDipUpright(const DipParameters& p) {
  CheckParameters("LinearizeDipUpright", p);
  const Eigen::Matrix2d M = DipMassMatrix(p, Eigen::Vector2d::Zero());
  Eigen::Matrix2d dG;  // dG/dq at q = 0
  const double top = p.m2 * p.c2;
  dG << -p.g * (p.m1 * p.c1 + p.m2 * p.l1 + top), -p.g * top, -p.g * top, -p.g * top;
  const Eigen::Matrix2d Minv = M.inverse();
  LinearModel model;
  model.A = Eigen::MatrixXd::Zero(4, 4);
  model.A.topRightCorner(2, 2).setIdentity();
  model.A.bottomLeftCorner(2, 2) = -Minv * dG;
  model.B = Eigen::MatrixXd::Zero(4, 2);
  model.B.bottomRows(2) = Minv;
  return model;
}

LqrWeights LeePaperLqrWeights(int case_number) {
  Require(case_number == 1 || case_number == 2, "LeePaperLqrWeights",
          Argument("case_number"), "must be 1 or 2");
  LqrWeights w;
  w.Q = Eigen::MatrixXd::Identity(4, 4);
  w.R = case_number == 1 ? Eigen::MatrixXd(Eigen::Vector2d(5.0, 0.2).asDiagonal())
                         : Eigen::MatrixXd((1e6 * Eigen::Vector2d(0.3, 10.0 / 3.0)).asDiagonal());
  return w;
}

}  // namespace balance::control
