#pragma once
// The library's version, one source of truth: project(VERSION) in CMakeLists.txt.
namespace rapidadapt {
const char* version();
}
