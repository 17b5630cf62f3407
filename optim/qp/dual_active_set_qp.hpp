#pragma once
// Dense strictly convex QP by the dual active-set method of Goldfarb & Idnani (1983),
// "A numerically stable dual method for solving strictly convex quadratic programs",
// Math. Programming 27:1-33:
//
//   min_d  1/2 d^T H d + g^T d   s.t.  Ae d + ce = 0,  Ai d + ci <= 0 <= Ai d + cl,  lower <= d <= upper.
//
// Each row of Ai has an upper side (ci = -infinity: none) and, when the caller passes cl, a
// lower side (cl = +infinity: none); a range is one row of Ai, not two.
// It works on J = L^{-T} Q (H = L L^T) and the triangular R of the active normals, both updated
// by Givens rotations, so adding or dropping a constraint costs O(n^2). Bounds are handled as
// unit normals without forming them. An optional elastic variable delta in [0, 1] relaxes
// inconsistent linearisations as in Kraft's SLSQP (DFVLR-FB 88-28, 1988): the constraints
// become Ae d + (1 - delta) ce = 0, Ai d + (1 - delta) max(ci, 0) + min(ci, 0) <= 0 and
// Ai d + (1 - delta) min(cl, 0) + max(cl, 0) >= 0, and delta^2 is penalised, so d = 0,
// delta = 1 is always feasible.

#include "optim/linalg/dot.hpp"
#include "optim/types.hpp"

#include <array>
#include <cmath>
#include <limits>

namespace pkc::optim {

enum class QpStatus { solved, infeasible, iteration_limit, not_positive_definite };

// The data of one QP, by reference; the caller owns every buffer.
template <int n, int me, int mi>
struct QpProblem {
  const Vector<n>& g;
  const Matrix<me, n>& Ae;
  const Vector<me>& ce;
  const Matrix<mi, n>& Ai;
  const Vector<mi>& ci;
  const Vector<n>& lower;  // -infinity / +infinity for absent bounds
  const Vector<n>& upper;
  const Vector<mi>* cl = nullptr;  // lower sides Ai d + cl >= 0; null: upper sides only
};

struct QpOptions {
  bool warm_start = false;        // add the previous solve's active set first
  bool elastic = false;           // relax the constraints with delta (see the header comment)
  double elastic_penalty = 1e6;   // weight of delta^2 / 2
  double violation_tolerance = 1e-12;  // relative to 1 + |right-hand side|
  // Active-set changes per run. A rejected warm start restarts cold with the whole budget, so a
  // solve makes at most twice this many.
  int max_iterations = 1000;
};

template <int n, int me, int mi>
class DualActiveSetQp {
public:
  static constexpr int nv = n + 1;  // the variables d plus the elastic variable delta

  // Takes H through a factor of its inverse, J J^T = H^{-1}, J nonsingular but of any form
  // (L^{-T} from a Cholesky factor, or L^{-T} Q with Q orthogonal, as a quasi-Newton method
  // updating J itself provides). By reference, like QpProblem's data: J must stay valid and
  // unchanged while solve() runs; each solve starts from it.
  void set_inverse_factor(const Matrix<n, n>& J) { inverse_factor_ = &J; }
  void set_inverse_factor(const Matrix<n, n>&& J) = delete;  // a temporary would dangle

  // Forget the active set remembered for warm starts.
  void clear_warm_start() { warm_count_ = 0; }

  [[nodiscard]] QpStatus solve(const QpProblem<n, me, mi>& p, const QpOptions& options)
  {
    if (inverse_factor_ == nullptr) {
      return QpStatus::not_positive_definite;
    }
    options_ = options;
    nva_ = options.elastic ? nv : n;
    iterations_ = 0;
    warm_accepted_ = false;
    compute_elastic_column(p);
    bool warm = options.warm_start && warm_count_ > 0;
    QpStatus status = run(p, warm);
    if (status == QpStatus::solved && warm && !warm_accepted_) {
      status = run(p, false);
    }
    if (status == QpStatus::solved) {
      extract();
    }
    return status;
  }

  const Vector<n>& d() const { return d_; }
  double delta() const { return nva_ == nv ? x_(n) : 0.0; }
  // Multipliers with H d + g + Ae^T lambda + Ai^T mu + z = 0, z = z_upper - z_lower; mu >= 0 where
  // the upper side of a row is active, mu <= 0 where its lower side is.
  const Vector<me>& lambda() const { return lambda_; }
  const Vector<mi>& mu() const { return mu_; }
  const Vector<n>& z() const { return z_bounds_; }
  int iterations() const { return iterations_; }  // the warm and the cold run together
  int active_count() const { return q_; }
  // True when the last solve started from the remembered active set (it was dual feasible).
  bool warm_start_accepted() const { return warm_accepted_; }

private:
  static constexpr int first_inequality = me;
  static constexpr int first_lower = me + mi;
  static constexpr int first_upper = me + mi + nv;
  static constexpr int first_row_lower = me + mi + 2 * nv;  // lower sides of the rows of Ai
  static constexpr int num_ids = me + 2 * mi + 2 * nv;
  static constexpr double inf = std::numeric_limits<double>::infinity();
  // A new normal whose component outside the active span is this small relative to its length
  // is treated as linearly dependent on the active normals.
  static constexpr double dependency_ratio = 1e-10;

  enum class AddResult { added, dependent, infeasible, iteration_limit };

  bool is_equality(int id) const { return id < first_inequality; }
  bool is_bound(int id) const { return id >= first_lower && id < first_row_lower; }

  void compute_elastic_column(const QpProblem<n, me, mi>& p)
  {
    for (int i = 0; i < me; ++i) {
      elastic_eq_(i) = -p.ce(i);
    }
    for (int i = 0; i < mi; ++i) {
      elastic_in_(i) = p.ci(i) > 0.0 ? p.ci(i) : 0.0;
    }
    if (p.cl != nullptr) {
      for (int i = 0; i < mi; ++i) {
        const double cl = (*p.cl)(i);
        elastic_lo_(i) = cl < 0.0 ? -cl : 0.0;
      }
    }
  }

  // Constraint id as n^T x >= b (or = b): its right-hand side b.
  double rhs(const QpProblem<n, me, mi>& p, int id) const
  {
    if (id < first_inequality) {
      return -p.ce(id);
    }
    if (id < first_lower) {
      return p.ci(id - first_inequality);
    }
    if (id < first_upper) {
      const int j = id - first_lower;
      return j < n ? p.lower(j) : 0.0;
    }
    if (id < first_row_lower) {
      const int j = id - first_upper;
      return j < n ? -p.upper(j) : -1.0;
    }
    return -(*p.cl)(id - first_row_lower);
  }

  // n^T v for constraint id over the active dimension.
  double normal_dot(const QpProblem<n, me, mi>& p, int id, const Vector<nv>& v) const
  {
    if (is_bound(id)) {
      return id < first_upper ? v(id - first_lower) : -v(id - first_upper);
    }
    double s = 0.0;
    if (id >= first_row_lower) {
      const int i = id - first_row_lower;
      for (int k = 0; k < n; ++k) {
        s += p.Ai(i, k) * v(k);
      }
      if (nva_ == nv) {
        s += elastic_lo_(i) * v(n);
      }
      return s;
    }
    if (id < first_inequality) {
      for (int k = 0; k < n; ++k) {
        s += p.Ae(id, k) * v(k);
      }
      if (nva_ == nv) {
        s += elastic_eq_(id) * v(n);
      }
      return s;
    }
    const int i = id - first_inequality;
    for (int k = 0; k < n; ++k) {
      s -= p.Ai(i, k) * v(k);
    }
    if (nva_ == nv) {
      s += elastic_in_(i) * v(n);
    }
    return s;
  }

  // dvec_ = J^T (sign n_id).
  void compute_dvec(const QpProblem<n, me, mi>& p, int id, double sign)
  {
    if (is_bound(id)) {
      const int j = id < first_upper ? id - first_lower : id - first_upper;
      const double s = id < first_upper ? sign : -sign;
      for (int k = 0; k < nva_; ++k) {
        dvec_(k) = s * factor_column(k)[j];
      }
      return;
    }
    if (id < first_inequality) {
      for (int k = 0; k < n; ++k) {
        normal_(k) = sign * p.Ae(id, k);
      }
      normal_(n) = sign * elastic_eq_(id);
    } else if (id >= first_row_lower) {
      const int i = id - first_row_lower;
      for (int k = 0; k < n; ++k) {
        normal_(k) = sign * p.Ai(i, k);
      }
      normal_(n) = sign * elastic_lo_(i);
    } else {
      const int i = id - first_inequality;
      for (int k = 0; k < n; ++k) {
        normal_(k) = -sign * p.Ai(i, k);
      }
      normal_(n) = sign * elastic_in_(i);
    }
    // Normals of collocation defects or of one joint's limits touch a few variables: over
    // their nonzeros alone, J^T normal costs O(n nnz) instead of O(n^2), with the same bits.
    int nonzeros = 0;
    for (int k = 0; k < nva_; ++k) {
      if (normal_(k) != 0.0) {
        normal_support_[static_cast<std::size_t>(nonzeros++)] = k;
      }
    }
    if (4 * nonzeros <= nva_) {
      for (int k = 0; k < nva_; ++k) {
        dvec_(k) = linalg::sparse_dot(factor_column(k), normal_.data(), nva_, normal_support_.data(), nonzeros);
      }
    } else {
      for (int k = 0; k < nva_; ++k) {
        dvec_(k) = linalg::dot(factor_column(k), normal_.data(), nva_);
      }
    }
  }

  // Each run has the whole iteration budget: a cold run after a rejected warm start is a solve
  // of its own. A warm run that rejects its start returns solved with warm_accepted_ false.
  QpStatus run(const QpProblem<n, me, mi>& p, bool warm)
  {
    run_iterations_ = 0;
    // Unconstrained minimum x = -H^{-1} a = -J J^T a, with a = (g, 0). J is read from the
    // caller's factor until the first change of the active set rotates it.
    factor_is_own_ = false;
    if (nva_ == nv) {
      own_factor();
    }
    for (int k = 0; k < nva_; ++k) {
      dvec_(k) = linalg::dot(factor_column(k), p.g.data(), n);
    }
    x_.setZero();
    for (int k = 0; k < nva_; ++k) {
      const double* Jk = factor_column(k);
      for (int i = 0; i < nva_; ++i) {
        x_(i) -= Jk[i] * dvec_(k);
      }
    }
    q_ = 0;
    active_flag_.fill(false);

    for (int id = 0; id < me; ++id) {
      const double s = normal_dot(p, id, x_) - rhs(p, id);
      const AddResult r = add_constraint(p, id, s > 0.0 ? -1.0 : 1.0, false);
      if (r != AddResult::added && r != AddResult::dependent) {
        return r == AddResult::infeasible ? QpStatus::infeasible : QpStatus::iteration_limit;
      }
    }

    if (warm) {
      // Solve on the remembered active set as if it were equalities; the start is a valid
      // Goldfarb-Idnani S-pair only if every inequality multiplier comes out non-negative.
      for (int w = 0; w < warm_count_; ++w) {
        const int id = warm_ids_[static_cast<std::size_t>(w)];
        if (is_bound(id) && (id - first_lower) % nv == n && nva_ != nv) {
          continue;
        }
        if (!side_is_present(p, id)) {
          continue;
        }
        const AddResult r = add_constraint(p, id, 1.0, true);
        if (r == AddResult::iteration_limit) {
          return QpStatus::solved;  // a start costing the whole budget is rejected: cold run
        }
      }
      for (int k = 0; k < q_; ++k) {
        if (!is_equality(active_[static_cast<std::size_t>(k)]) && u_[static_cast<std::size_t>(k)] < 0.0) {
          return QpStatus::solved;  // caller restarts cold: warm_accepted_ stays false
        }
      }
      warm_accepted_ = true;
    }

    for (;;) {
      int worst = -1;
      double worst_slack = 0.0;
      compute_inequality_slacks(p);
      for (int i = 0; i < mi; ++i) {
        const int id = first_inequality + i;
        if (!active_flag_[static_cast<std::size_t>(id)] && slack_(i) < -tolerance(p, id) &&
            slack_(i) < worst_slack) {
          worst = id;
          worst_slack = slack_(i);
        }
      }
      if (p.cl != nullptr) {
        for (int i = 0; i < mi; ++i) {
          const int id = first_row_lower + i;
          if (!active_flag_[static_cast<std::size_t>(id)] && slack_lo_(i) < -tolerance(p, id) &&
              slack_lo_(i) < worst_slack) {
            worst = id;
            worst_slack = slack_lo_(i);
          }
        }
      }
      for (int j = 0; j < nva_; ++j) {
        const double lo = j < n ? p.lower(j) : 0.0;
        const double hi = j < n ? p.upper(j) : 1.0;
        const int lo_id = first_lower + j;
        const int hi_id = first_upper + j;
        if (lo > -inf && !active_flag_[static_cast<std::size_t>(lo_id)]) {
          const double s = x_(j) - lo;
          if (s < -tolerance(p, lo_id) && s < worst_slack) {
            worst = lo_id;
            worst_slack = s;
          }
        }
        if (hi < inf && !active_flag_[static_cast<std::size_t>(hi_id)]) {
          const double s = hi - x_(j);
          if (s < -tolerance(p, hi_id) && s < worst_slack) {
            worst = hi_id;
            worst_slack = s;
          }
        }
      }
      if (worst < 0) {
        return QpStatus::solved;
      }
      const AddResult r = add_constraint(p, worst, 1.0, false);
      if (r == AddResult::infeasible) {
        return QpStatus::infeasible;
      }
      if (r == AddResult::iteration_limit) {
        return QpStatus::iteration_limit;
      }
    }
  }

  // Whether constraint id exists in this QP: absent bounds and row sides have an infinite
  // right-hand side (a remembered active set may name them after the caller dropped them).
  bool side_is_present(const QpProblem<n, me, mi>& p, int id) const
  {
    if (id < first_inequality) {
      return true;
    }
    if (id >= first_row_lower && p.cl == nullptr) {
      return false;
    }
    return std::isfinite(rhs(p, id));
  }

  double tolerance(const QpProblem<n, me, mi>& p, int id) const
  {
    return options_.violation_tolerance * (1.0 + std::abs(rhs(p, id)));
  }

  void compute_inequality_slacks(const QpProblem<n, me, mi>& p)
  {
    if (p.cl != nullptr) {
      compute_two_sided_slacks(p);
      return;
    }
    // s = -(Ai d) + max(ci, 0) delta - ci, column by column for contiguous access.
    for (int i = 0; i < mi; ++i) {
      slack_(i) = -p.ci(i);
    }
    for (int k = 0; k < n; ++k) {
      const double* a = p.Ai.data() + static_cast<Eigen::Index>(k) * mi;
      const double xk = x_(k);
      for (int i = 0; i < mi; ++i) {
        slack_(i) -= a[i] * xk;
      }
    }
    if (nva_ == nv) {
      for (int i = 0; i < mi; ++i) {
        slack_(i) += elastic_in_(i) * x_(n);
      }
    }
  }

  // One pass for Ai d, then both sides: s_upper = -(Ai d) + max(ci, 0) delta - ci and
  // s_lower = Ai d + max(-cl, 0) delta + cl (infinite where a side is absent).
  void compute_two_sided_slacks(const QpProblem<n, me, mi>& p)
  {
    row_value_.setZero();
    for (int k = 0; k < n; ++k) {
      const double* a = p.Ai.data() + static_cast<Eigen::Index>(k) * mi;
      const double xk = x_(k);
      for (int i = 0; i < mi; ++i) {
        row_value_(i) += a[i] * xk;
      }
    }
    const double delta = nva_ == nv ? x_(n) : 0.0;
    for (int i = 0; i < mi; ++i) {
      slack_(i) = -p.ci(i) - row_value_(i) + elastic_in_(i) * delta;
      slack_lo_(i) = (*p.cl)(i) + row_value_(i) + elastic_lo_(i) * delta;
    }
  }

  // Goldfarb-Idnani steps 2a-2c for constraint id (normal scaled by sign): primal and dual
  // steps, dropping blocking active inequalities, until id is active. forced adds it at the
  // full step whatever the sign of the multipliers (warm start).
  AddResult add_constraint(const QpProblem<n, me, mi>& p, int id, double sign, bool forced)
  {
    double u_new = 0.0;
    for (;;) {
      ++iterations_;
      if (++run_iterations_ > options_.max_iterations) {
        return AddResult::iteration_limit;
      }
      compute_dvec(p, id, sign);
      // z = J2 d2 (primal direction), r = R^{-1} d1 (change of the active multipliers).
      direction_.setZero();
      double d2_norm2 = 0.0;
      double d_norm2 = 0.0;
      for (int k = 0; k < nva_; ++k) {
        d_norm2 += dvec_(k) * dvec_(k);
      }
      for (int k = q_; k < nva_; ++k) {
        d2_norm2 += dvec_(k) * dvec_(k);
      }
      add_factor_columns_times_dvec();
      for (int k = 0; k < q_; ++k) {
        r_(k) = dvec_(k);
      }
      for (int i = q_ - 1; i >= 0; --i) {
        r_(i) /= R_(i, i);
        for (int k = 0; k < i; ++k) {
          r_(k) -= R_(k, i) * r_(i);
        }
      }

      double t1 = inf;
      int drop = -1;
      if (!forced) {
        for (int k = 0; k < q_; ++k) {
          if (!is_equality(active_[static_cast<std::size_t>(k)]) && r_(k) > 0.0) {
            const double ratio = u_[static_cast<std::size_t>(k)] / r_(k);
            if (ratio < t1) {
              t1 = ratio;
              drop = k;
            }
          }
        }
      }
      const bool dependent = d2_norm2 <= dependency_ratio * dependency_ratio * d_norm2 || d_norm2 == 0.0;
      const double slack = sign * (normal_dot(p, id, x_) - rhs(p, id));
      const double t2 = dependent ? inf : -slack / d2_norm2;
      if (forced) {
        if (dependent) {
          return AddResult::dependent;
        }
      } else if (dependent && drop < 0) {
        // Nothing to drop (step 2c): a dependent equality the active set already satisfies is
        // redundant and stays inactive; any other dependent constraint is inconsistent.
        return is_equality(id) && std::abs(slack) <= tolerance(p, id) ? AddResult::dependent : AddResult::infeasible;
      }
      const double t = forced ? t2 : (t1 < t2 ? t1 : t2);

      if (!dependent) {
        for (int i = 0; i < nva_; ++i) {
          x_(i) += t * direction_(i);
        }
      }
      for (int k = 0; k < q_; ++k) {
        u_[static_cast<std::size_t>(k)] -= t * r_(k);
      }
      u_new += t;
      if (!dependent && (forced || t2 <= t1)) {
        append_active(id, sign, u_new);
        return AddResult::added;
      }
      drop_active(drop);
    }
  }

  // direction += J2 d2, column by column as a running sum per entry; four columns per pass over
  // direction give the same bits with a quarter of its loads and stores.
  void add_factor_columns_times_dvec()
  {
    double* z = direction_.data();
    int k = q_;
    for (; k + 4 <= nva_; k += 4) {
      const double* J0 = factor_column(k);
      const double* J1 = factor_column(k + 1);
      const double* J2 = factor_column(k + 2);
      const double* J3 = factor_column(k + 3);
      const double d0 = dvec_(k);
      const double d1 = dvec_(k + 1);
      const double d2 = dvec_(k + 2);
      const double d3 = dvec_(k + 3);
      for (int i = 0; i < nva_; ++i) {
        z[i] = (((z[i] + J0[i] * d0) + J1[i] * d1) + J2[i] * d2) + J3[i] * d3;
      }
    }
    for (; k < nva_; ++k) {
      const double* Jk = factor_column(k);
      const double dk = dvec_(k);
      for (int i = 0; i < nva_; ++i) {
        z[i] += Jk[i] * dk;
      }
    }
  }

  // Column k of J: the caller's inverse factor until the active set first changes, then the copy
  // the Givens rotations update. Without a constraint entering (often so in an SQP's unconstrained
  // steps) the n x n copy is never made.
  const double* factor_column(int k) const
  {
    return factor_is_own_ ? J_.data() + k * nv : inverse_factor_->data() + static_cast<Eigen::Index>(k) * n;
  }

  // J with the elastic variable's row and column: J_(n, n) = 1 / sqrt(elastic_penalty).
  void own_factor()
  {
    if (factor_is_own_) {
      return;
    }
    J_.template topLeftCorner<n, n>() = *inverse_factor_;
    J_.template bottomRows<1>().setZero();
    J_.template rightCols<1>().setZero();
    if (nva_ == nv) {
      J_(n, n) = 1.0 / std::sqrt(options_.elastic_penalty);
    }
    factor_is_own_ = true;
  }

  // Rotates dvec_(q..) onto dvec_(q) (columns of J alike) and appends it as column q of R.
  void append_active(int id, double sign, double u)
  {
    own_factor();
    for (int j = nva_ - 1; j > q_; --j) {
      const double a = dvec_(j - 1);
      const double b = dvec_(j);
      const auto jj = static_cast<std::size_t>(j);
      rotated_[jj] = b != 0.0;
      if (b == 0.0) {
        continue;
      }
      const double h = std::hypot(a, b);
      rotation_c_[jj] = a / h;
      rotation_s_[jj] = b / h;
      dvec_(j - 1) = h;
      dvec_(j) = 0.0;
    }
    rotate_factor_columns();
    for (int i = 0; i <= q_; ++i) {
      R_(i, q_) = dvec_(i);
    }
    const auto k = static_cast<std::size_t>(q_);
    active_[k] = id;
    sign_[k] = sign;
    u_[k] = u;
    active_flag_[static_cast<std::size_t>(id)] = true;
    ++q_;
  }

  // Applies the rotations of columns (j - 1, j) of J, j = nva - 1 down to q + 1, as
  // [J_{j-1} J_j] <- [c J_{j-1} + s J_j, -s J_{j-1} + c J_j], a block of rows at a time: the
  // running column j - 1 is carried in a 16-entry local block (in L1; SSE2 spills part of it)
  // instead of being written back to J and read again by the next rotation. Each entry sees the operations of one rotation after another, in the same order,
  // so J gets the bits of rotating whole columns pair by pair.
  void rotate_factor_columns()
  {
    constexpr int kRows = 16;
    double* J = J_.data();
    for (int i0 = 0; i0 < nva_; i0 += kRows) {
      const int rows = nva_ - i0 < kRows ? nva_ - i0 : kRows;
      double t[kRows];
      const double* last = J + static_cast<Eigen::Index>(nva_ - 1) * nv + i0;
      for (int r = 0; r < rows; ++r) {
        t[r] = last[r];
      }
      for (int j = nva_ - 1; j > q_; --j) {
        double* Ja = J + static_cast<Eigen::Index>(j - 1) * nv + i0;
        double* Jb = J + static_cast<Eigen::Index>(j) * nv + i0;
        const auto jj = static_cast<std::size_t>(j);
        if (!rotated_[jj]) {
          for (int r = 0; r < rows; ++r) {
            Jb[r] = t[r];
            t[r] = Ja[r];
          }
          continue;
        }
        const double c = rotation_c_[jj];
        const double s = rotation_s_[jj];
        for (int r = 0; r < rows; ++r) {
          const double ja = Ja[r];
          Jb[r] = -s * ja + c * t[r];
          t[r] = c * ja + s * t[r];
        }
      }
      double* first = J + static_cast<Eigen::Index>(q_) * nv + i0;
      for (int r = 0; r < rows; ++r) {
        first[r] = t[r];
      }
    }
  }

  // Removes active entry k: shifts R's columns left, restores triangularity by Givens on rows.
  void drop_active(int k)
  {
    own_factor();
    active_flag_[static_cast<std::size_t>(active_[static_cast<std::size_t>(k)])] = false;
    for (int j = k; j < q_ - 1; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      active_[jj] = active_[jj + 1];
      sign_[jj] = sign_[jj + 1];
      u_[jj] = u_[jj + 1];
      for (int i = 0; i <= j + 1; ++i) {
        R_(i, j) = R_(i, j + 1);
      }
    }
    --q_;
    for (int j = k; j < q_; ++j) {
      const double a = R_(j, j);
      const double b = R_(j + 1, j);
      if (b == 0.0) {
        continue;
      }
      const double h = std::hypot(a, b);
      const double c = a / h;
      const double s = b / h;
      R_(j, j) = h;
      R_(j + 1, j) = 0.0;
      for (int col = j + 1; col < q_; ++col) {
        const double ra = R_(j, col);
        const double rb = R_(j + 1, col);
        R_(j, col) = c * ra + s * rb;
        R_(j + 1, col) = -s * ra + c * rb;
      }
      double* Ja = J_.data() + j * nv;
      double* Jb = J_.data() + (j + 1) * nv;
      for (int i = 0; i < nva_; ++i) {
        const double ja = Ja[i];
        const double jb = Jb[i];
        Ja[i] = c * ja + s * jb;
        Jb[i] = -s * ja + c * jb;
      }
    }
  }

  // Multipliers in the caller's signs; the active set is remembered unless the QP was relaxed.
  void extract()
  {
    d_ = x_.template head<n>();
    lambda_.setZero();
    mu_.setZero();
    z_bounds_.setZero();
    if (nva_ == n) {
      warm_count_ = 0;
    }
    for (int k = 0; k < q_; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      const int id = active_[kk];
      const double u = u_[kk];
      if (id < first_inequality) {
        lambda_(id) = -sign_[kk] * u;
        continue;
      }
      if (id >= first_row_lower) {
        mu_(id - first_row_lower) = -u;
      } else if (id < first_lower) {
        mu_(id - first_inequality) = u;
      } else if (id < first_upper) {
        if (id - first_lower < n) {
          z_bounds_(id - first_lower) -= u;
        }
      } else if (id - first_upper < n) {
        z_bounds_(id - first_upper) += u;
      }
      const bool elastic_bound = is_bound(id) && (id - first_lower) % nv == n;
      if (nva_ == n && !elastic_bound) {
        warm_ids_[static_cast<std::size_t>(warm_count_++)] = id;
      }
    }
  }

  QpOptions options_{};
  const Matrix<n, n>* inverse_factor_ = nullptr;
  int nva_ = n;
  int q_ = 0;
  int iterations_ = 0;      // every run of the last solve
  int run_iterations_ = 0;  // the current run, against options_.max_iterations
  bool warm_accepted_ = false;
  int warm_count_ = 0;

  bool factor_is_own_ = false;
  Matrix<nv, nv> J_;
  Matrix<nv, nv> R_;
  Vector<nv> x_;
  Vector<nv> dvec_;
  Vector<nv> direction_;
  Vector<nv> r_;
  Vector<nv> normal_;
  std::array<int, nv> normal_support_{};  // indices of normal_'s nonzeros
  std::array<double, nv> rotation_c_{};     // the Givens rotations append_active applies to J
  std::array<double, nv> rotation_s_{};
  std::array<bool, nv> rotated_{};          // false: dvec_(j) was already zero, no rotation
  Vector<mi> slack_;
  Vector<mi> slack_lo_;
  Vector<mi> row_value_;
  Vector<me> elastic_eq_;
  Vector<mi> elastic_in_;
  Vector<mi> elastic_lo_;
  std::array<int, nv> active_{};
  std::array<double, nv> sign_{};
  std::array<double, nv> u_{};
  std::array<int, nv> warm_ids_{};
  std::array<bool, num_ids> active_flag_{};

  Vector<n> d_;
  Vector<me> lambda_;
  Vector<mi> mu_;
  Vector<n> z_bounds_;
};

}  // namespace pkc::optim
