// The compiled Slotine-Li regressor kernel of regressor_ctrl (optional; docs/accel.md).
//
// One Python call does what RobotModel.regressor's pure-Python hot path does with two
// Pinocchio calls and four NumPy operations, with the same arithmetic in the same order:
//
//     t = vr / 4,   Y = Y_P(q, v + t, ar) - Y_P^0(q, v - t, 0)
//
// (Y_P: pinocchio::computeJointTorqueRegressor of the model, Y_P^0: of its copy with zero
// gravity; the polarisation identity is derived in docs/derivations.md, section 1). The
// Pinocchio routine is called with Eigen::VectorXd arguments, the types of the explicit
// instantiation in libpinocchio_default that the Python binding also runs, so the result
// is bit for bit the pure-Python one (tested).
//
// Inputs are checked here, cheaply: each must be a NumPy float64 array (exact type, native
// byte order, 1-D, the model's size, any stride) and every entry finite. Anything else
// returns None, and the caller takes its validating path, which raises the specific
// error (or converts, e.g. a list) -- so this file needs no error messages of its own.
//
// Built by `python -m regressor_ctrl.accel build` against the installed Pinocchio's headers;
// the module is tied to that exact Pinocchio and NumPy build (the cache key holds both).

#include <pinocchio/context.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/regressor.hpp>

#include <boost/python.hpp>

#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <cmath>
#include <cstring>

namespace bp = boost::python;

typedef pinocchio::ModelTpl<double, 0, pinocchio::JointCollectionDefaultTpl> Model;
typedef pinocchio::DataTpl<double, 0, pinocchio::JointCollectionDefaultTpl> Data;
typedef Eigen::Map<const Eigen::VectorXd, 0, Eigen::InnerStride<>> StridedVector;
typedef Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
  RowMajorMap;

namespace
{
  // Copy a float64 NumPy vector of size n into out; false (out untouched or partly
  // written) for anything else or a NaN/inf entry.
  bool read_vector(PyObject * obj, Eigen::Index n, Eigen::VectorXd & out)
  {
    if (!PyArray_CheckExact(obj))
      return false;
    PyArrayObject * a = reinterpret_cast<PyArrayObject *>(obj);
    if (
      PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != n
      || !PyArray_ISALIGNED(a) || !PyArray_ISNOTSWAPPED(a))
      return false;
    const npy_intp stride = PyArray_STRIDE(a, 0);
    if (stride % static_cast<npy_intp>(sizeof(double)) != 0)
      return false;
    const StridedVector x(
      static_cast<const double *>(PyArray_DATA(a)), n,
      Eigen::InnerStride<>(stride / static_cast<npy_intp>(sizeof(double))));
    for (Eigen::Index i = 0; i < n; ++i)
    {
      const double xi = x[i];
      if (!std::isfinite(xi))
        return false;
      out[i] = xi;
    }
    return true;
  }

  // A float64 array of any shape as a new row-major matrix (rows x cols; a vector is
  // one column); throws on anything else (set-up only, never in a step).
  Eigen::MatrixXd read_matrix(bp::object obj, Eigen::Index rows, Eigen::Index cols)
  {
    PyObject * arr = PyArray_FROM_OTF(obj.ptr(), NPY_DOUBLE, NPY_ARRAY_IN_ARRAY);
    if (arr == nullptr)
      bp::throw_error_already_set();
    bp::object owner{bp::handle<>(arr)};
    PyArrayObject * a = reinterpret_cast<PyArrayObject *>(arr);
    if (PyArray_SIZE(a) != rows * cols)
      throw std::invalid_argument("set-up array of the wrong size");
    typedef Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> RowMajor;
    return Eigen::Map<const RowMajor>(static_cast<const double *>(PyArray_DATA(a)), rows, cols);
  }

  PyObject * new_array(Eigen::Index rows, Eigen::Index cols)
  {
    npy_intp dims[2] = {static_cast<npy_intp>(rows), static_cast<npy_intp>(cols)};
    PyObject * out = PyArray_SimpleNew(cols < 0 ? 1 : 2, dims, NPY_DOUBLE);
    if (out == nullptr)
      bp::throw_error_already_set();
    return out;
  }

  double * data_of(PyObject * arr)
  {
    return static_cast<double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(arr)));
  }
} // namespace

// Holds the two Python model objects (the caller's model and its zero-gravity copy, as
// the pure-Python path does) and a Data of its own, so one kernel serves one thread.
class SlotineLiKernel
{
public:
  SlotineLiKernel(bp::object model, bp::object model_no_gravity)
  : model_owner_(model)
  , model0_owner_(model_no_gravity)
  , model_(&bp::extract<const Model &>(model)())
  , model0_(&bp::extract<const Model &>(model_no_gravity)())
  , data_(*model_)
  , q_(model_->nq)
  , v_(model_->nv)
  , vr_(model_->nv)
  , ar_(model_->nv)
  , w_(model_->nv)
  , zero_(Eigen::VectorXd::Zero(model_->nv))
  , cols_(10 * (static_cast<Eigen::Index>(model_->njoints) - 1))
  {
    if (
      model0_->nq != model_->nq || model0_->nv != model_->nv
      || model0_->njoints != model_->njoints)
      throw std::invalid_argument("the zero-gravity model must be a copy of the model");
  }

  int nq() const { return model_->nq; }
  int nv() const { return model_->nv; }
  bp::object model() const { return model_owner_; }
  bp::object model_no_gravity() const { return model0_owner_; }

  // Y(q, v, vr, ar), shape (nv, 10 * (njoints - 1)), a new C-ordered array; None when an
  // input is not a finite float64 vector of the right size.
  bp::object regressor(bp::object q, bp::object v, bp::object vr, bp::object ar)
  {
    const Eigen::Index nq = model_->nq, nv = model_->nv;
    if (
      !read_vector(q.ptr(), nq, q_) || !read_vector(v.ptr(), nv, v_)
      || !read_vector(vr.ptr(), nv, vr_) || !read_vector(ar.ptr(), nv, ar_))
      return bp::object();
    PyObject * out = new_array(nv, cols_);
    bp::object result{bp::handle<>(out)};
    RowMajorMap Y(data_of(out), nv, cols_);
    compute(q_, v_, vr_, ar_, Y);
    return result;
  }

protected:
  // The polarisation: t = vr / 4 (exact: a power of two), w = v + t, then v - t, as the
  // NumPy path does.
  template<typename Out>
  void compute(
    const Eigen::VectorXd & q,
    const Eigen::VectorXd & v,
    const Eigen::VectorXd & vr,
    const Eigen::VectorXd & ar,
    Out & Y)
  {
    w_ = v + 0.25 * vr;
    Y = pinocchio::computeJointTorqueRegressor(*model_, data_, q, w_, ar);
    w_ = v - 0.25 * vr;
    Y -= pinocchio::computeJointTorqueRegressor(*model0_, data_, q, w_, zero_);
  }

  bp::object model_owner_, model0_owner_;
  const Model * model_;
  const Model * model0_;
  Data data_;
  Eigen::VectorXd q_, v_, vr_, ar_, w_, zero_;
  Eigen::Index cols_;
};

// One step of AdaptiveController for the laws it covers (the Python side decides, see
// regressor_ctrl.accel.adaptive_step): the reference signals, the regressor, the adapted
// columns, the adaptation law (explicit Euler or trapezoid, diagonal or full Gamma, dead
// zone, frozen estimates; no bounds, sigma or projection) and the torque, with the
// operations of the Python step in the same order. Elementwise operations are bit for bit
// the Python ones; the products (Y^T s, Y a_hat, full gains) sum in Eigen's order, so they
// agree to rounding.
class AdaptiveStep : public SlotineLiKernel
{
public:
  // lambda_diag / lambda_full: Lambda as a vector or a matrix (the other None); kd_diag /
  // kd_full likewise (both None: Remark 3); lam: its scalar (0: the joint law); columns:
  // indices of Y_full's adapted columns (None: all); block: S's non-zero rows (None: a
  // selection); offset: the known parameters (None: none); gamma_diag: -Gamma_ii, or
  // gamma_full: Gamma; discrete: explicit Euler (else trapezoid).
  AdaptiveStep(
    bp::object model,
    bp::object model_no_gravity,
    bp::object lambda_diag,
    bp::object lambda_full,
    bp::object kd_diag,
    bp::object kd_full,
    double lam,
    bp::object columns,
    bp::object block,
    bp::object offset,
    bp::object gamma_diag,
    bp::object gamma_full,
    bool discrete)
  : SlotineLiKernel(model, model_no_gravity)
  , lam_(lam)
  , discrete_(discrete)
  , qd_(model_->nv)
  , vd_(model_->nv)
  , ad_(model_->nv)
  , Y_full_(model_->nv, cols_)
  {
    const Eigen::Index n = model_->nv;
    if (model_->nq != n)
      throw std::invalid_argument("the compiled step needs nq == nv");
    has_ld_ = !lambda_diag.is_none();
    if (has_ld_)
      ld_ = read_matrix(lambda_diag, n, 1).col(0);
    else
      lm_ = read_matrix(lambda_full, n, n);
    kd_mode_ = !kd_diag.is_none() ? 1 : (!kd_full.is_none() ? 2 : 0);
    if (kd_mode_ == 1)
      kdd_ = read_matrix(kd_diag, n, 1).col(0);
    else if (kd_mode_ == 2)
      kdm_ = read_matrix(kd_full, n, n);
    if (!columns.is_none())
    {
      const Eigen::Index k = bp::len(columns);
      columns_.resize(k);
      for (Eigen::Index i = 0; i < k; ++i)
      {
        const long c = bp::extract<long>(columns[i]);
        if (c < 0 || c >= cols_)
          throw std::invalid_argument("column index out of range");
        columns_[i] = c;
      }
    }
    const Eigen::Index picked = columns.is_none() ? cols_ : columns_.size();
    has_block_ = !block.is_none();
    if (has_block_)
    {
      const Eigen::Index m = bp::len(block[0]);
      block_ = read_matrix(block, picked, m);
      m_ = m;
    }
    else
      m_ = picked;
    has_offset_ = !offset.is_none();
    if (has_offset_)
      offset_ = read_matrix(offset, cols_, 1).col(0);
    has_gdiag_ = !gamma_diag.is_none();
    if (has_gdiag_)
      gdiag_ = read_matrix(gamma_diag, m_, 1).col(0);
    else
      gamma_ = read_matrix(gamma_full, m_, m_);
    Ysel_.resize(n, picked);
  }

  int n_coordinates() const { return static_cast<int>(m_); }

  // (tau, s, Y, a_hat, rate, adapting) of one step; None when a measurement is not a
  // finite float64 vector of size nv, or the state arrays are not float64 of size m.
  // a_hat and rate: the law's estimate and held rate before the step; frozen: a bool
  // array of size m, or None; dead_zone: delta (rad/s, 0: none); dt: time since the last
  // sample (0 for the first: no update).
  bp::object step(
    bp::object q,
    bp::object v,
    bp::object q_d,
    bp::object v_d,
    bp::object a_d,
    bp::object a_hat,
    bp::object rate,
    bp::object frozen,
    double dead_zone,
    double dt)
  {
    const Eigen::Index n = model_->nv, m = m_;
    if (
      !read_vector(q.ptr(), n, q_) || !read_vector(v.ptr(), n, v_)
      || !read_vector(q_d.ptr(), n, qd_) || !read_vector(v_d.ptr(), n, vd_)
      || !read_vector(a_d.ptr(), n, ad_))
      return bp::object();
    PyArrayObject * a_arr = as_state(a_hat.ptr(), m);
    PyArrayObject * r_arr = as_state(rate.ptr(), m);
    if (a_arr == nullptr || r_arr == nullptr)
      return bp::object();
    const bool * frozen_mask = nullptr;
    if (!frozen.is_none())
    {
      PyObject * f = frozen.ptr();
      if (
        !PyArray_CheckExact(f) || PyArray_TYPE(reinterpret_cast<PyArrayObject *>(f)) != NPY_BOOL
        || PyArray_SIZE(reinterpret_cast<PyArrayObject *>(f)) != m
        || !PyArray_IS_C_CONTIGUOUS(reinterpret_cast<PyArrayObject *>(f)))
        return bp::object();
      frozen_mask = static_cast<const bool *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(f)));
    }
    // _signals: e, e_dot, Lambda e, the reference velocity and acceleration, s
    const Eigen::VectorXd e = q_ - qd_;
    const Eigen::VectorXd e_dot = v_ - vd_;
    Eigen::VectorXd Le, qr_ddot;
    if (has_ld_)
    {
      Le = ld_.cwiseProduct(e);
      qr_ddot = ad_ - ld_.cwiseProduct(e_dot);
    }
    else
    {
      Le = lm_ * e;
      qr_ddot = ad_ - lm_ * e_dot;
    }
    const Eigen::VectorXd qr_dot = vd_ - Le;
    PyObject * s_obj = new_array(n, -1);
    bp::object s_owner{bp::handle<>(s_obj)};
    Eigen::Map<Eigen::VectorXd> s(data_of(s_obj), n);
    s = e_dot + Le;
    if (lam_ != 0.0)
      qr_ddot = qr_ddot - lam_ * s;
    // the regressor and the adapted columns
    compute(q_, v_, qr_dot, qr_ddot, Y_full_);
    PyObject * Y_obj = new_array(n, m);
    bp::object Y_owner{bp::handle<>(Y_obj)};
    RowMajorMap Y(data_of(Y_obj), n, m);
    if (columns_.size() == 0)
      Y = Y_full_;
    else
    {
      for (Eigen::Index j = 0; j < columns_.size(); ++j)
        Ysel_.col(j) = Y_full_.col(columns_[j]);
      if (has_block_)
        Y.noalias() = Ysel_ * block_;
      else
        Y = Ysel_;
    }
    // the law: the dead zone, the held rate applied over dt, the new rate
    const Eigen::VectorXd Yts = Y.transpose() * s;
    const bool adapting = dead_zone == 0.0 || std::sqrt(s.dot(s)) > dead_zone;
    PyObject * r_obj = new_array(m, -1);
    bp::object r_owner{bp::handle<>(r_obj)};
    Eigen::Map<Eigen::VectorXd> r(data_of(r_obj), m);
    if (!adapting)
      r.setZero();
    else if (has_gdiag_)
    {
      r = gdiag_.cwiseProduct(Yts);
      if (frozen_mask != nullptr)
        for (Eigen::Index i = 0; i < m; ++i)
          if (frozen_mask[i])
            r[i] = 0.0;
    }
    else
      r = -(gamma_ * Yts);
    const Eigen::Map<const Eigen::VectorXd> a_old(
      static_cast<const double *>(PyArray_DATA(a_arr)), m);
    bp::object a_new_owner = a_hat;  // no update: the same array
    if (dt > 0.0)
    {
      const Eigen::Map<const Eigen::VectorXd> r_old(
        static_cast<const double *>(PyArray_DATA(r_arr)), m);
      PyObject * a_obj = new_array(m, -1);
      a_new_owner = bp::object{bp::handle<>(a_obj)};
      Eigen::Map<Eigen::VectorXd> a_new(data_of(a_obj), m);
      if (discrete_)
        a_new = a_old + dt * r_old;
      else
        a_new = a_old + 0.5 * (dt * r_old + dt * r);
    }
    const Eigen::Map<const Eigen::VectorXd> a_use(
      static_cast<const double *>(
        PyArray_DATA(reinterpret_cast<PyArrayObject *>(a_new_owner.ptr()))),
      m);
    // the torque
    PyObject * tau_obj = new_array(n, -1);
    bp::object tau_owner{bp::handle<>(tau_obj)};
    Eigen::Map<Eigen::VectorXd> tau(data_of(tau_obj), n);
    tau.noalias() = Y * a_use;
    if (has_offset_)
      tau.noalias() += Y_full_ * offset_;
    if (kd_mode_ == 1)
      tau -= kdd_.cwiseProduct(s);
    else if (kd_mode_ == 2)
      tau.noalias() -= kdm_ * s;
    return bp::make_tuple(tau_owner, s_owner, Y_owner, a_new_owner, r_owner, adapting);
  }

private:
  static PyArrayObject * as_state(PyObject * obj, Eigen::Index m)
  {
    if (!PyArray_CheckExact(obj))
      return nullptr;
    PyArrayObject * a = reinterpret_cast<PyArrayObject *>(obj);
    if (
      PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != m
      || !PyArray_IS_C_CONTIGUOUS(a) || !PyArray_ISNOTSWAPPED(a))
      return nullptr;
    return a;
  }

  double lam_;
  bool discrete_, has_ld_ = false, has_block_ = false, has_offset_ = false, has_gdiag_ = false;
  int kd_mode_ = 0;
  Eigen::Index m_ = 0;
  Eigen::VectorXd qd_, vd_, ad_, ld_, kdd_, offset_, gdiag_;
  Eigen::MatrixXd lm_, kdm_, block_, gamma_, Y_full_, Ysel_;
  Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1> columns_;
};

namespace
{
  void * init_numpy()
  {
    import_array();
    return nullptr;
  }
} // namespace

BOOST_PYTHON_MODULE(_slotine_li_kernel)
{
  init_numpy();
  bp::scope().attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;
  bp::scope().attr("NUMPY_ABI_VERSION") = static_cast<unsigned>(NPY_ABI_VERSION);
  bp::class_<SlotineLiKernel, boost::noncopyable>(
    "SlotineLiKernel",
    "Y(q, v, vr, ar) = Y_P(q, v + vr/4, ar) - Y_P^0(q, v - vr/4, 0) in one call.",
    bp::init<bp::object, bp::object>(bp::args("self", "model", "model_no_gravity")))
    .add_property("nq", &SlotineLiKernel::nq)
    .add_property("nv", &SlotineLiKernel::nv)
    .add_property("model", &SlotineLiKernel::model)
    .add_property("model_no_gravity", &SlotineLiKernel::model_no_gravity)
    .def(
      "regressor", &SlotineLiKernel::regressor, bp::args("self", "q", "v", "vr", "ar"),
      "The regressor, or None when an input is not a finite float64 vector of its size.");
  bp::class_<AdaptiveStep, bp::bases<SlotineLiKernel>, boost::noncopyable>(
    "AdaptiveStep",
    "One AdaptiveController step (reference signals, regressor, law, torque) in one call.",
    bp::init<
      bp::object, bp::object, bp::object, bp::object, bp::object, bp::object, double,
      bp::object, bp::object, bp::object, bp::object, bp::object, bool>(bp::args(
      "self", "model", "model_no_gravity", "lambda_diag", "lambda_full", "kd_diag",
      "kd_full", "lam", "columns", "block", "offset", "gamma_diag", "gamma_full",
      "discrete")))
    .add_property("n_coordinates", &AdaptiveStep::n_coordinates)
    .def(
      "step", &AdaptiveStep::step,
      bp::args(
        "self", "q", "v", "q_d", "v_d", "a_d", "a_hat", "rate", "frozen", "dead_zone", "dt"),
      "(tau, s, Y, a_hat, rate, adapting), or None for inputs it does not take.");
}
