// scenes/specimen.hpp -- the material characterisation of the paper (Chaufer et al. 2023,
// Sec. 2 and Figure 3) run in the solver: uniaxial tension or compression of a cylindrical
// specimen at a constant engineering strain rate (0.02 /s and 20 /s in the paper), and
// three-point bending of a circular beam (the rib specimen), with their closed-form answers.
//
// Quasi-static loading in an explicit solver: the specimen is loaded over t_load, and the run is
// quasi-static when t_load is long against the time a bar wave takes along the specimen
// (t_wave = L / sqrt(E / rho)). Where the physical ratio t_load / t_wave exceeds the target
// `quasi_static_ratio`, the density is scaled up by s = (ratio / target)^2 (mass scaling, the
// usual practice for slow tests; the strain rate seen by the material is unchanged, so rate
// effects stay right). The run reports s and the largest kinetic / internal energy ratio.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/model.hpp"

namespace blunt {

struct UniaxialTest {
  bool tension = true;
  double rate = 20.0;      // engineering strain rate, 1/s
  double strain = 0.2;     // final engineering strain (magnitude)
  double diameter = 10e-3;  // m
  double length = 0.0;      // m; 0: 2 D in tension, D in compression (no buckling to 50 %)
  int core_cells = 2, ring_cells = 1, layers = 8;
  int samples = 200;
  double quasi_static_ratio = 500.0;
  int threads = 1;
  std::optional<HourglassParams> hourglass;  // none: default_hourglass(material)
};

struct SpecimenPoint {
  double time;         // s
  double eng_strain;   // -
  double eng_stress;   // Pa (force / initial area; compression negative)
  double true_strain;  // ln(L / L0)
  double true_stress;  // Pa (force / current area, current area = volume / length)
  double closed_form;  // Pa, closed-form true stress at this strain (NaN where none)
};

struct SpecimenResult {
  std::vector<SpecimenPoint> points;
  std::string closed_form;  // what the closed-form column is
  double mass_scale = 1.0;
  double max_kinetic_ratio = 0.0;  // max kinetic / internal energy over the second half
  std::int64_t cycles = 0;
  std::size_t elements = 0;
  double wall_seconds = 0.0;
  bool broken = false;  // every element eroded (failure strain reached); the run stopped there
  bool failed = false;  // the solver stopped (inverted element, NaN)
  std::string failure;
};

SpecimenResult run_uniaxial(const MaterialParams& mat, const UniaxialTest& test);

// Fills points[i].closed_form with the closed-form true stress in uniaxial stress along the
// recorded strain path (time, true_strain): E ln(L/L0) for the hypoelastic model; the
// Johnson-Cook curve E (eps - eps_p) = sig_y(eps_p, rate) up to the failure strain; the
// incompressible Ogden curve sum mu_k (lambda^a_k - lambda^(-a_k/2)); for the visco-hyperelastic
// model that curve through the Prony hereditary integral. Returns what the column is.
std::string uniaxial_closed_form(const MaterialParams& mat, std::vector<SpecimenPoint>& points);

// Three-point bending. With `cortical` set, the beam is HUByx's section (Chaufer et al. 2023,
// Sec. 2.1): the hexahedra are the trabecular core (the material passed to
// run_three_point_bending) and 4-node shells of `cortical` with `cortical_thickness` cover the
// lateral exterior surface (the O-grid's outer faces along the span; the end sections stay bare),
// sharing the core's surface nodes, normals outward. Modelling choice: the shell's midsurface is
// the core's surface (diameter d = `diameter`), so the cortical layer is the annulus of thickness
// t centred on it, d - t to d + t (it overlaps the core's outer t / 2, which keeps its own
// stiffness: the section as modelled, not HUByx's shell outside the core). The closed form is then
//   E I = E_tra pi d^4 / 64 + E_cor I_shell,  I_shell = pi / 64 [(d + t)^4 - (d - t)^4],
// the numerator of Eq. 1 with Eq. 2's core and this annulus in place of Eq. 3's. The Timoshenko
// value takes kappa G A as the core's (solid circle) plus the annulus's (area pi d t, Cowper's
// thin-tube kappa = 2 (1 + nu) / (4 + 3 nu)), an estimate; the first mode's period (the loading
// time) uses this E I and the mass per length of both.
struct BendingTest {
  double diameter = 10e-3;  // m (the core's with a cortical shell)
  double span = 160e-3;     // m, between the supports
  double deflection = 0.0;  // m, final mid-span deflection; 0: span / 400
  int core_cells = 2, ring_cells = 2;
  int layers = 0;         // along the span (even); 0: span / (D / 4), elements of aspect ~1.5
  double periods = 10.0;  // loading time in periods of the first bending mode
  HourglassParams hourglass{0.0, 0.1};
  int threads = 1;
  std::optional<MaterialParams> cortical;  // none: a homogeneous beam of hexahedra
  double cortical_thickness = 0.0;         // m, the shell's thickness t (> 0 with `cortical`)
  HourglassParams cortical_hourglass{0.0, 0.05};  // the shells' (ShellControl's default)
};

struct BendingResult {
  double stiffness = 0.0;             // F / delta from the solver (slope over the second half), N/m
  double euler_bernoulli = 0.0;       // 48 E I / L^3 (E I of the section as modelled), N/m
  double timoshenko = 0.0;            // with the shear deflection F L / (4 kappa G A), N/m
  double rigidity = 0.0;              // E I, N m^2
  double young = 0.0, poisson = 0.0;  // small-strain moduli of the (core) material (Pa, -)
  std::int64_t cycles = 0;
  std::size_t elements = 0;  // hexahedra and shells
  std::size_t shells = 0;
  double wall_seconds = 0.0;
};

// Three-point bending of a circular beam: the end sections rest on supports (their nodes held
// in z, free to rotate), the mid-span section is pushed down at a ramped velocity (by symmetry it
// translates without rotating; the shell nodes there have their rotations about y and z held,
// the mirror symmetry's). Small-strain moduli of elastic, Johnson-Cook and Ogden models.
// Throws InputError for odd core_cells or a cortical shell without a thickness in (0, D).
BendingResult run_three_point_bending(const MaterialParams& mat, const BendingTest& test);

// Small-strain Young's modulus and Poisson ratio of any model.
void small_strain_moduli(const MaterialParams& m, double& young, double& poisson);

}  // namespace blunt
