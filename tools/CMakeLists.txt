# Tools users run beside the emulator (issue 3+).
