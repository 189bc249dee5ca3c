# Writes OUT (a C++ source) defining `std::string_view NAMESPACE::NAME()` that returns the bytes of
# IN, so that a text asset (a style sheet, a script) is compiled into the binary instead of being
# read at run time or kept as a C++ string literal. Run by a build rule whenever IN changes.
# Usage: cmake -DIN=<file> -DOUT=<file.cpp> -DHEADER=<include declaring NAME> -DNAMESPACE=<ns> -DNAME=<fn>
#        -P embed_file.cmake
file(READ "${IN}" hex HEX)
string(LENGTH "${hex}" n)
math(EXPR size "${n} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
# 16 bytes to a line (CMake's regular expressions have no {n}).
string(REPEAT "0x[0-9a-f][0-9a-f]," 16 line)
string(REGEX REPLACE "(${line})" "\\1\n  " bytes "${bytes}")
file(WRITE "${OUT}" "// Generated from ${IN} by cmake/embed_file.cmake; do not edit.\n"
  "#include \"${HEADER}\"\n\n"
  "namespace ${NAMESPACE} {\n\n"
  "namespace {\n"
  "const unsigned char k_${NAME}[] = {\n  ${bytes}0x00};\n"
  "}  // namespace\n\n"
  "std::string_view ${NAME}() { return {reinterpret_cast<const char*>(k_${NAME}), ${size}}; }\n\n"
  "}  // namespace ${NAMESPACE}\n")
