#pragma once
// One thread at a time per world, learner, teacher, loop, scenario, run (design.md §5.4, issue 19).
//
// ControlLoop.run_ticks and Run.execute release the GIL while they run, so without a guard another
// Python thread could reset the world, step the loop or feed the learner under them (Box2D and
// the stores are not thread-safe: that aborted the process). Those calls mark every object they
// use as busy (BusyScope, a registry touched only with the GIL held), and every binding of these
// classes checks, before it runs, that neither self nor any argument is busy in another thread:
// if one is, it raises RuntimeError naming the object and the call that holds it. Callbacks from
// the busy call itself (a Python teacher or learner, on the same thread) may still use them.
//
// guarded_class<T> is py::class_<T> whose def / def_static / def_property* / def_readonly /
// def_readwrite wrap each function in that check; its Python signatures are unchanged.
#include <pybind11/pybind11.h>

#include <initializer_list>
#include <string>
#include <thread>
#include <type_traits>
#include <unordered_map>
#include <utility>
#include <vector>

namespace rapidadapt::bindings {

struct BusyEntry {
  const char* holder;  // the call that holds it, e.g. "ControlLoop.run_ticks"
  const char* what;    // the object's class, e.g. "World"
  std::thread::id thread;
};

inline std::unordered_map<const void*, BusyEntry>& busy_registry() {
  static std::unordered_map<const void*, BusyEntry> registry;
  return registry;
}

// The address of the whole object (a learner seen through its Learner base and as a
// PolicyLearner is one object).
template <class T>
const void* identity(const T& x) {
  if constexpr (std::is_polymorphic_v<T>) return dynamic_cast<const void*>(&x);
  else return static_cast<const void*>(&x);
}

[[noreturn]] inline void throw_busy(const BusyEntry& e) {
  throw std::runtime_error(std::string("this ") + e.what + " is in use by " + e.holder +
                           " in another thread: a world, learner, teacher, loop, scenario or run may be used by one "
                           "thread at a time (give each thread its own, or wait for the call to return)");
}

inline void check_idle(const void* p) {
  auto& r = busy_registry();
  if (r.empty() || !p) return;
  const auto it = r.find(p);
  if (it != r.end() && it->second.thread != std::this_thread::get_id()) throw_busy(it->second);
}

template <class A>
void check_arg(const A& a) {
  using D = std::remove_cv_t<std::remove_reference_t<A>>;
  if constexpr (std::is_pointer_v<D>) {
    using P = std::remove_cv_t<std::remove_pointer_t<D>>;
    if constexpr (std::is_class_v<P>) {
      if (a) check_idle(identity(*a));
    }
  } else if constexpr (std::is_class_v<D> && !std::is_base_of_v<pybind11::handle, D>) {
    check_idle(identity(a));
  }
}

// Marks objects busy for its lifetime (create it before releasing the GIL, in the same scope, so
// it is destroyed after the GIL is taken back). Throws RuntimeError if one is busy elsewhere.
class BusyScope {
 public:
  struct Item {
    const void* object;
    const char* what;
  };
  BusyScope(std::initializer_list<Item> items, const char* holder) {
    auto& r = busy_registry();
    for (const Item& i : items) check_idle(i.object);
    for (const Item& i : items) {
      if (i.object && r.emplace(i.object, BusyEntry{holder, i.what, std::this_thread::get_id()}).second) mine_.push_back(i.object);
    }
  }
  ~BusyScope() {
    for (const void* p : mine_) busy_registry().erase(p);
  }
  BusyScope(const BusyScope&) = delete;
  BusyScope& operator=(const BusyScope&) = delete;

 private:
  std::vector<const void*> mine_;
};

namespace busy_detail {

template <class F, class R, class... A>
auto checked(F f, R (*)(A...)) {
  return [f = std::move(f)](A... a) -> R {
    (check_arg<A>(a), ...);
    return f(std::forward<A>(a)...);
  };
}

template <class L, class = void>
struct call_signature {};  // not a plain callable (a cpp_function, a generic lambda): left as is
template <class L>
struct call_signature<L, std::void_t<decltype(&L::operator())>> : call_signature<decltype(&L::operator())> {};
template <class L, class R, class... A>
struct call_signature<R (L::*)(A...) const> {
  using type = R (*)(A...);
};
template <class L, class R, class... A>
struct call_signature<R (L::*)(A...)> {
  using type = R (*)(A...);
};
template <class L, class R, class... A>
struct call_signature<R (L::*)(A...) const noexcept> {
  using type = R (*)(A...);
};
template <class R, class... A>
struct call_signature<R (*)(A...)> {
  using type = R (*)(A...);
};

template <class F, class = void>
struct has_signature : std::false_type {};
template <class F>
struct has_signature<F, std::void_t<typename call_signature<F>::type>> : std::true_type {};

}  // namespace busy_detail

template <class F>
auto guard(F f);

template <class R, class C, class... A>
auto guard_member(R (C::*f)(A...)) {
  return guard([f](C& c, A... a) -> R { return (c.*f)(std::forward<A>(a)...); });
}
template <class R, class C, class... A>
auto guard_member(R (C::*f)(A...) const) {
  return guard([f](const C& c, A... a) -> R { return (c.*f)(std::forward<A>(a)...); });
}
template <class R, class C, class... A>
auto guard_member(R (C::*f)(A...) noexcept) {
  return guard([f](C& c, A... a) -> R { return (c.*f)(std::forward<A>(a)...); });
}
template <class R, class C, class... A>
auto guard_member(R (C::*f)(A...) const noexcept) {
  return guard([f](const C& c, A... a) -> R { return (c.*f)(std::forward<A>(a)...); });
}

// f with the busy check of every class-typed argument in front; anything it cannot see through
// is returned unchanged.
template <class F>
auto guard(F f) {
  using D = std::decay_t<F>;
  if constexpr (std::is_member_function_pointer_v<D>) {
    return guard_member(f);
  } else if constexpr (busy_detail::has_signature<D>::value) {
    return busy_detail::checked(std::move(f), typename busy_detail::call_signature<D>::type{nullptr});
  } else {
    return f;
  }
}

template <class T, class... Options>
class guarded_class : public pybind11::class_<T, Options...> {
  using Base = pybind11::class_<T, Options...>;

 public:
  using Base::Base;

  template <class Func, class... Extra>
  guarded_class& def(const char* name, Func&& f, const Extra&... extra) {
    Base::def(name, guard(std::forward<Func>(f)), extra...);
    return *this;
  }
  template <class... Args, class... Extra>
  guarded_class& def(const pybind11::detail::initimpl::constructor<Args...>& init, const Extra&... extra) {
    Base::def(init, extra...);
    return *this;
  }
  template <class... Args, class... Extra>
  guarded_class& def(pybind11::detail::initimpl::factory<Args...>&& init, const Extra&... extra) {
    Base::def(std::move(init), extra...);
    return *this;
  }
  template <class... Args, class... Extra>
  guarded_class& def(pybind11::detail::initimpl::pickle_factory<Args...>&& pickle, const Extra&... extra) {
    Base::def(std::move(pickle), extra...);
    return *this;
  }
  template <class Func, class... Extra>
  guarded_class& def_static(const char* name, Func&& f, const Extra&... extra) {
    Base::def_static(name, guard(std::forward<Func>(f)), extra...);
    return *this;
  }
  template <class Getter, class... Extra>
  guarded_class& def_property_readonly(const char* name, const Getter& fget, const Extra&... extra) {
    Base::def_property_readonly(name, guard(fget), extra...);
    return *this;
  }
  template <class Getter, class Setter, class... Extra>
  guarded_class& def_property(const char* name, const Getter& fget, const Setter& fset, const Extra&... extra) {
    Base::def_property(name, guard(fget), guard(fset), extra...);
    return *this;
  }
  template <class C, class D, class... Extra>
  guarded_class& def_readonly(const char* name, const D C::*pm, const Extra&... extra) {
    static_assert(std::is_same_v<C, T> || std::is_base_of_v<C, T>, "def_readonly of another class");
    Base::def_property_readonly(name, guard([pm](const T& c) -> const D& { return c.*pm; }), extra...);
    return *this;
  }
  template <class C, class D, class... Extra>
  guarded_class& def_readwrite(const char* name, D C::*pm, const Extra&... extra) {
    static_assert(std::is_same_v<C, T> || std::is_base_of_v<C, T>, "def_readwrite of another class");
    Base::def_property(name, guard([pm](const T& c) -> const D& { return c.*pm; }),
                       guard([pm](T& c, const D& value) { c.*pm = value; }), extra...);
    return *this;
  }
};

}  // namespace rapidadapt::bindings
