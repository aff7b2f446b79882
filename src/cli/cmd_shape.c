#include "cli/cli.h"
int cli_cmd_shape(int argc, char **argv){(void)argc;(void)argv;return 2;}
