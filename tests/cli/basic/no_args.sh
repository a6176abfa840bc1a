$VB
