# Provenance of the workbench's output files: SHA-256 digests (OpenSSL libcrypto) and UTC times.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
drivecal_module(provenance
  SOURCES src/provenance.cpp
  PUBLIC_DEPS drivecal::core
  PRIVATE_DEPS OpenSSL::Crypto)
