# Chatter detection at run time (docs/chatter.md): sliding-window spectrum of a drive-derived
# signal, energy away from the tooth-passing and spindle harmonics. FFTW3 stays private: no FFTW
# type in a public header.
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

drivecal_module(chatter
  SOURCES
    src/chatter_detector.cpp
    src/chatter_options.cpp
    src/real_fft.cpp
  PUBLIC_DEPS drivecal::core
  PRIVATE_DEPS PkgConfig::FFTW3)
