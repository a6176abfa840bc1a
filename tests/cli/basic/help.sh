$VB --help
