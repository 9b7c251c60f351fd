#pragma once
// Branch models of the contact values chi_ij(phi) and their weighted fits
// (docs/fitting.md §1-2). Ceres does the fitting; no Ceres type appears here.
#include <array>
#include <string>
#include <vector>

#include "granmix/core/termination.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/mixture.hpp"

namespace granmix::fitting {

enum class Branch { fluid, s1 };
std::string to_string(Branch b);
Branch parse_branch(const std::string& name);  // throws ParameterError("branch", ...)

// Fluid (Eq. F1): chi(phi) = (1 + c1 phi + c2 phi^2) / (1 - phi/phi_J)^2: chi -> 1 as phi -> 0,
//   diverging at random close packing phi_J (default 0.84).
// S1 (Eq. F2):    chi(phi) = A / (1 - sqrt(phi/phi_cp)) + B: free-volume divergence at the S1
//   close packing phi_cp = pi (1 + q^2) / (4 a_min^2), a_min = max(sigma_L, sqrt(2) sigma_SL).
struct PairFit {
  bool fitted = false;          // false: the pair is held at chi = 0 (S-S in S1 without contacts)
  std::array<double, 2> parameters{0, 0};  // (c1, c2) or (A, B)
  // Row-major 2 x 2, scaled by error_scale^2 (docs/fitting.md §2).
  std::array<double, 4> covariance{0, 0, 0, 0};
  double chi2 = 0;
  int points = 0;
  double p_value = 1;           // P(chi2 >= observed | the model holds), dof = points - 2
  double error_scale = 1;       // sqrt(chi2/dof) when > 1, else 1
  bool rejected = false;        // p_value < kRejectPValue: the data reject the form
  double reduced_chi2() const { return points > 2 ? chi2 / (points - 2) : 0.0; }
  double error(int k) const;
};

// A fit whose chi-square has a p-value below this is reported as rejected by the data.
inline constexpr double kRejectPValue = 1e-3;
// P(X >= chi2) for X ~ chi-square with dof degrees of freedom (1 for dof <= 0).
double chi2_p_value(double chi2, int dof);

struct ChiBranchModel {
  Branch branch = Branch::fluid;
  double divergence = 0.84;     // phi_J (fluid) or phi_cp (S1)
  std::array<PairFit, 3> pairs; // SS, LS, LL

  double chi(int pair, double phi) const;
  // d chi / d parameters at phi (for error propagation).
  std::array<double, 2> gradient(int pair, double phi) const;
  theory::ContactValues evaluate(double phi) const;
  // Standard error of chi_pair(phi) from the parameter covariance.
  double chi_error(int pair, double phi) const;
  // The model as a theory::ContactValueModel, valid on (0, divergence).
  std::unique_ptr<theory::ContactValueModel> as_contact_model() const;
};

struct ChiPoint {
  double phi;
  std::array<double, 3> chi, error;  // SS, LS, LL
};

struct ChiFitOptions {
  Branch branch = Branch::fluid;
  double divergence = 0.0;  // 0: phi_J = 0.84 (fluid) or the S1 close packing of the mixture
  void validate() const;  // throws granmix::ParameterError
  bool IsValid(std::string* error) const;
};

struct ChiFitSummary {
  ChiBranchModel model;
  // converged when every fitted pair's solve did; else the first pair's that did not
  // (granmix/core/termination.hpp; an unusable solve throws NoSolution instead).
  Termination termination = Termination::converged;
  bool rejected = false;  // some pair's form is rejected by the data (PairFit::rejected)
  bool ill_conditioned = false;
  std::string warning;
  bool converged() const { return termination == Termination::converged; }
  std::string BriefReport() const;
};

// Weighted least squares per pair (weights 1/error^2). Needs >= 3 points per fitted
// pair; a pair whose chi are all 0 (S-S in S1) is held at 0. Throws InputError.
ChiFitSummary fit_chi_branch(const std::vector<ChiPoint>& data, const theory::Mixture& mixture,
                             const ChiFitOptions& options);

// The S1 close packing is theory::s1_close_packing (docs/kinetic-theory.md Eq. 29).

}  // namespace granmix::fitting
