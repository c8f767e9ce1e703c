# Script mode: writes INPUT as a byte array named SYMBOL into OUTPUT.
file(READ ${INPUT} content HEX)
string(LENGTH "${content}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${content}")
file(WRITE ${OUTPUT} "// Generated from ${INPUT}.\n#include <cstddef>\nnamespace coactive::embedded {\nextern const unsigned char ${SYMBOL}[] = {${bytes} 0x00};\nextern const std::size_t ${SYMBOL}_size = ${size};\n}\n")
