// Force-included into every fuzz translation unit (fuzz/CMakeLists.txt). toml++ 3.3.0 is used here header-only, so
// that its parser is instrumented, but its internal debug asserts are compiled out as they are in the release
// library the main build links (Debian's libtomlplusplus.so): one of them (`parse_key` on a table header such as
// `[\x02]` or `[[[1]]]`, upstream marzer/tomlplusplus#301) fires where the release parser goes on to report an
// ordinary parse error. ASan and UBSan still check what the parser does after it.
#pragma once
#define TOML_ASSERT(expr) static_cast<void>(0)
