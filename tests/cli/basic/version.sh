$VB --version
