#pragma once
// aarvis-template model DIR DIAMETER_M CENTRE_M [OUT.toml [OUT.png]]:
// exit status, or -1 for a usage error.
int model_command(int argc, char** argv);
