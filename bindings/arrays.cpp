#include "arrays.hpp"

#include <climits>

namespace py = pybind11;

namespace rapidadapt::bindings {
namespace {

py::array as_array(const py::handle& obj, const std::string& name) {
  py::array a = py::array::ensure(obj);
  if (!a) throw py::type_error(name + " must be array-like (a numpy array or a sequence of numbers)");
  return a;
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

}  // namespace

py::array_t<double, py::array::c_style> float_array(const py::handle& obj, const std::string& name) {
  py::array a = as_array(obj, name);
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::type_error(name + " must be a numeric array (integer or floating dtype); got dtype " + dtype_text(a));
  }
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

py::array_t<int, py::array::c_style> int_array(const py::handle& obj, const std::string& name) {
  py::array a = as_array(obj, name);
  const char kind = a.dtype().kind();
  if (kind != 'i' && kind != 'u') {
    throw py::type_error(name + " must be an integer array; got dtype " + dtype_text(a));
  }
  auto wide = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(a);
  const long long* p = wide.data();
  for (py::ssize_t i = 0; i < wide.size(); ++i) {
    if (p[i] < INT_MIN || p[i] > INT_MAX) {
      throw py::value_error(name + " holds " + std::to_string(p[i]) + ", which does not fit a 32-bit integer");
    }
  }
  return py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(wide);
}

void require_ndim(const py::array& a, int ndim, const std::string& name, const std::string& shape_text) {
  if (a.ndim() != ndim) {
    throw py::value_error(name + " must have shape " + shape_text + "; got an array with " +
                          std::to_string(a.ndim()) + " dimension(s)");
  }
}

Eigen::VectorXd float_vector(const py::handle& obj, const std::string& name) {
  auto a = float_array(obj, name);
  require_ndim(a, 1, name, "(n,)");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

RowMatrixXd float_matrix(const py::handle& obj, const std::string& name) {
  auto a = float_array(obj, name);
  require_ndim(a, 2, name, "(rows, columns)");
  return Eigen::Map<const RowMatrixXd>(a.data(), a.shape(0), a.shape(1));
}

Eigen::VectorXi int_vector(const py::handle& obj, const std::string& name) {
  auto a = int_array(obj, name);
  require_ndim(a, 1, name, "(n,)");
  return Eigen::Map<const Eigen::VectorXi>(a.data(), a.shape(0));
}

RowMatrixXi int_matrix(const py::handle& obj, const std::string& name) {
  auto a = int_array(obj, name);
  require_ndim(a, 2, name, "(rows, columns)");
  return Eigen::Map<const RowMatrixXi>(a.data(), a.shape(0), a.shape(1));
}

}  // namespace rapidadapt::bindings
