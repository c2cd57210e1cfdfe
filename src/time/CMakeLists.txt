# placeholder: owned by the time work
