# placeholder: owned by the reference work
