$VB frobnicate
