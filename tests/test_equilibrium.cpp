// Force equilibrium after each solve: every particle's net force, summed contact by contact from the
// law (E2, E3) with the solved velocities — not from the assembled matrix — is below tolerance.
#include <gtest/gtest.h>

#include "test_support.hpp"

using namespace sinter;

TEST(Equilibrium, EveryParticleIsForceFreeAfterEachSolve) {
  test::SinteringStart st(400, 2.5e-6, 0);
  Sample& s = st.s;
  ContactNetwork& net = st.net;
  const SinteringLaw& law = st.law;
  QuasiStaticSinterer& q = st.q;
  const int n = int(s.p.size());
  for (int step = 0; step < 8; ++step) {
    q.step(s, net, 0.0);
    Eigen::VectorXd V;
    q.solve_velocities(s, net, V);
    Eigen::VectorXd F = Eigen::VectorXd::Zero(3 * (n + 1));
    double fs_max = 0.0;
    for (std::size_t c = 0; c < net.size(); ++c) {
      const ContactGeometry g = contact_geometry(s, net, c);
      const bool plane = net.kind[c] != ContactKind::Pair;
      const double dhdt = indentation_rate(net, c, g, V, n);
      const double N = law.normal_force(net.a2[c], g.r_star, dhdt);  // E2, compression positive
      const auto t = law.evaluate(net.a2[c], g.r_star, plane);
      Vec3 vj = Vec3::Zero();
      if (net.kind[c] == ContactKind::Pair) vj = V.segment<3>(3 * net.j[c]);
      else if (net.kind[c] == ContactKind::Top) vj = Vec3(0, 0, V[3 * n + 2]);
      Vec3 du = vj - V.segment<3>(3 * net.i[c]);
      du -= du.dot(g.n) * g.n;
      const Vec3 T = t.c_t * du;  // E3: force on i from the tangential relative velocity
      const Vec3 fi = -N * g.n + T;
      F.segment<3>(3 * net.i[c]) += fi;
      if (net.kind[c] == ContactKind::Pair) F.segment<3>(3 * net.j[c]) -= fi;
      else if (net.kind[c] == ContactKind::Top) F[3 * n + 2] -= fi.z();
      fs_max = std::max(fs_max, t.f_s);
    }
    F[3 * n] = F[3 * n + 1] = 0.0;  // the plate is guided in x, y
    EXPECT_LT(F.lpNorm<Eigen::Infinity>() / fs_max, 1e-6) << "step " << step;
  }
}
