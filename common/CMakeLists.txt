# What every module shares: the error type. Header-only, C++ standard library only.
footholds_library(common COMPONENT capture HEADERS error.h percent.h recording.h)
