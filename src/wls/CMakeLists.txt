# placeholder: owned by the wls work
