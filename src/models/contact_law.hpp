#pragma once
/// The contact-law concept: what a stepper and the generic assembly may ask of a law.
///
/// A contact law `L` is a small value type (the shape of HOOMD-blue's pair evaluators):
///   `L::Params`                 its parameters (law_params.hpp), checked once by `explicit L(const Params&)`
///   `L::Input`                  what it is given for one contact: ContactInput, or a struct derived
///                               from it when the law keeps a reference state (the elastic bond)
///   `ContactResponse respond(const Input&) const`
///                               the force on the contact's first end and the 3×3 tangent block
///   `double grow(const Input&, double dh) const`
///                               the state update: bond radius² (m²) after the indentation changed by
///                               dh (m) from the state in Input; a law without bond growth returns in.a2
///   `double step_error(const Input&, double rate, double tolerance) const`
///                               a-posteriori error of respond() averaged over a step of in.dt, for an
///                               indentation rate (m/s), relative to `tolerance` (accept if <= 1);
///                               0 for a law whose response does not depend on the step
///   `double indentation_scale(const Input&, double floor) const`
///                               the change of indentation (m) that changes the contact's state by
///                               its own size (the frozen step limit |Δh| <= max_dh · scale), at
///                               least floor · R*
/// The assembly loop (assemble_law in assembly/contact_assembly.hpp) only calls respond() and never
/// names a law; the steppers call the other members in their step control. Laws are selected by
/// keyword in law_registry.hpp and tabulated per material pair by LawTable (law_table.hpp).
/// is_contact_law<L> checks the members at compile time (each law's header asserts it).
#include <Eigen/Core>
#include <type_traits>
#include <utility>

namespace sinter {

/// One contact as a law sees it: geometry and bond state at the evaluation point.
struct ContactInput {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  ///< unit normal from the first end towards the second
  double h = 0.0;          ///< indentation R_i + R_j − |x_j − x_i| (m; a plane: R_i − distance), > 0 overlaps
  double r_star = 0.0;     ///< effective radius R* (m): R_i R_j/(R_i + R_j), or R_i on a plane
  bool plane = false;      ///< a particle–plane contact
  double a2 = 0.0;         ///< bond radius squared (m²): the contact's state
  double dt = 0.0;         ///< length (s) of the step the response is averaged over; 0 = instantaneous
};

/// A law's answer for one contact. The assembler adds C at (i,i), (j,j), −C at (i,j), (j,i), f to
/// F_i and −f to F_j: the force on i is f + C (v_j − v_i) (viscous laws, C in N s/m) or, for an
/// elastic law linearized about the current positions, f − C (u_i − u_j) (C in N/m).
struct ContactResponse {
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();  ///< tangent block, N s/m or N/m (symmetric)
  Eigen::Vector3d f = Eigen::Vector3d::Zero();  ///< force on the first end at zero relative motion, N
  double scale = 0.0;   ///< the contact's force scale (N), for the equilibrium check's reference
  double bound = 0.0;   ///< upper bound of C's eigenvalues (N s/m or N/m), for an explicit stability limit
  double energy = 0.0;  ///< stored elastic energy (J); 0 for a dissipative law
};

/// Compile-time check of the concept's members (see the file comment).
template <class L, class = void>
struct is_contact_law : std::false_type {};
template <class L>
struct is_contact_law<
    L, std::void_t<typename L::Params, typename L::Input,
                   decltype(std::declval<const L&>().respond(std::declval<const typename L::Input&>())),
                   decltype(std::declval<const L&>().grow(std::declval<const typename L::Input&>(), 0.0)),
                   decltype(std::declval<const L&>().step_error(std::declval<const typename L::Input&>(), 0.0, 0.0)),
                   decltype(std::declval<const L&>().indentation_scale(std::declval<const typename L::Input&>(), 0.0))>>
    : std::is_same<decltype(std::declval<const L&>().respond(std::declval<const typename L::Input&>())),
                   ContactResponse> {};

/// Bond radius² (m²) after the indentation of a Coble bond changes by dh (m): E4 integrated,
/// a² + 4 R* dh, never decreasing.
inline double coble_bond_radius2(double a2, double r_star, double dh) {
  return dh > 0.0 ? a2 + 4.0 * r_star * dh : a2;
}

}  // namespace sinter
