// Generated from a GSE scene by tests/pov.rs: its [[blob]] objects as POV-Ray sees them.
#version 3.7;
global_settings { assumed_gamma 1.0 }
background { rgb 0 }
camera { perspective location <0e0, 2.6e0, 7.4e0> direction <0e0, -3.2006596599210796e-1, -9.473952593366396e-1> right <7.279404685324047e-1, -0e0, 0e0> up <0e0, 6.896473489668925e-1, -2.3298896924557178e-1> }
blob {
  threshold 6e-1
  sphere { <-1.8e0, -2e-1, 3e-1>, 1.3e0, strength 1e0 }
  sphere { <-9e-1, 2e-1, -2e-1>, 1.3e0, strength 1e0 }
  sphere { <0e0, 0e0, 0e0>, 1.4e0, strength 1e0 }
  sphere { <9e-1, 3e-1, 3e-1>, 1.3e0, strength 1e0 }
  sphere { <1.7e0, -1e-1, -2e-1>, 1.2e0, strength 1e0 }
  sphere { <5e-1, -9e-1, 1.1e0>, 8e-1, strength 1e0 }
  sphere { <0e0, 9e-1, 2e-1>, 9e-1, strength -1e0 }
  pigment { rgb 1 } finish { ambient 1 diffuse 0 }
}
